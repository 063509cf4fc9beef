#include "corpora/study/study_options.h"

#include <algorithm>

#include "core/error.h"
#include "core/text.h"

namespace plavis::study {

std::vector<std::string> AllLooks() { return {"beads", "teleconference"}; }

std::vector<tracker::AppearanceKind> AllKinds() {
  using tracker::AppearanceKind;
  return {AppearanceKind::kTexLin, AppearanceKind::kTexCst, AppearanceKind::kLaLin,
          AppearanceKind::kLaCst};
}

void StudyOptions::Check() const {
  if (out.empty()) throw core::InputError("--out: the study folder is required");
  if (session.empty() != model.empty()) {
    throw core::InputError(
        "--model and --session: give both (the model and the session it was built from) or "
        "neither (the study films the default session and builds the model itself)");
  }
  if (looks.empty()) throw core::InputError("--looks: at least one look");
  for (const std::string& look : looks) {
    if (look != "beads" && look != "teleconference")
      throw core::InputError("--looks: '" + look + "', expected beads or teleconference");
  }
  if (kinds.empty()) throw core::InputError("--kinds: at least one appearance model");
  if (sentences < 1 || sentences > kThesisSentenceCount) {
    throw core::InputError("--sentences: expected 1 … 77 or all, got " + std::to_string(sentences));
  }
  if (threads < 1 || threads > 64)
    throw core::InputError("--threads: expected 1 … 64, got " + std::to_string(threads));
  search.Check();
}

StudyOptions StudyOptions::Effective() const {
  StudyOptions o = *this;
  if (quick) {
    o.sentences = std::min(o.sentences, 2);
    o.looks.resize(std::min<std::size_t>(o.looks.size(), 1));
  }
  return o;
}

std::vector<std::string> ParseLooks(std::string_view list, std::string_view option) {
  std::vector<std::string> looks;
  for (const std::string_view item : core::Split(list, ',')) {
    const std::string look(core::Trim(item));
    if (look != "beads" && look != "teleconference") {
      throw core::InputError(std::string(option) + ": '" + look +
                             "', expected a comma-separated list of beads, teleconference");
    }
    if (std::find(looks.begin(), looks.end(), look) == looks.end()) looks.push_back(look);
  }
  if (looks.empty()) throw core::InputError(std::string(option) + ": at least one look");
  return looks;
}

std::vector<tracker::AppearanceKind> ParseKinds(std::string_view list, std::string_view option) {
  std::vector<tracker::AppearanceKind> kinds;
  for (const std::string_view item : core::Split(list, ',')) {
    const auto kind =
        tracker::ParseAppearanceKind(std::string(core::Trim(item)), std::string(option));
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
  }
  if (kinds.empty())
    throw core::InputError(std::string(option) + ": at least one appearance model");
  return kinds;
}

int ParseSentenceCount(std::string_view text, std::string_view option) {
  const std::string_view t = core::Trim(text);
  if (t == "all") return kThesisSentenceCount;
  const auto n = core::ParseInt(t);
  if (!n || *n < 1 || *n > kThesisSentenceCount) {
    throw core::InputError(std::string(option) + ": '" + std::string(t) +
                           "', expected a number of sentences from 1 to 77, or all");
  }
  return static_cast<int>(*n);
}

}  // namespace plavis::study
