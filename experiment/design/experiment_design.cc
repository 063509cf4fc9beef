#include "experiment/design/experiment_design.h"

#include <algorithm>
#include <fstream>
#include <set>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/random.h"
#include "core/text.h"

namespace plavis::experiment {
namespace {

using core::Json;

/// Draws `count` stimuli from `pool` (indices into set.stimuli): without replacement, the pool
/// refilled when exhausted; with `no_repeat`, never the same file as the previous one (`prev`,
/// updated). Returns false at a dead end (every remaining stimulus equals the previous one).
bool DrawSequence(core::Rng& rng, const std::vector<int>& pool, int count, bool no_repeat,
                  const StimulusSet& set, int* prev, std::vector<int>* out) {
  std::vector<int> remaining;
  for (int k = 0; k < count; ++k) {
    if (remaining.empty()) remaining = pool;
    std::vector<int> allowed;  // positions in `remaining`
    for (int i = 0; i < static_cast<int>(remaining.size()); ++i) {
      if (!no_repeat || *prev < 0 || set.stimuli[remaining[i]].file != set.stimuli[*prev].file)
        allowed.push_back(i);
    }
    if (allowed.empty()) return false;
    const int pick = allowed[core::UniformIndex(rng, allowed.size())];
    *prev = remaining[pick];
    out->push_back(remaining[pick]);
    remaining.erase(remaining.begin() + pick);
  }
  return true;
}

}  // namespace

std::optional<int> ExperimentDesign::ButtonOf(std::string_view label) const {
  for (int i = 0; i < static_cast<int>(responses.size()); ++i)
    if (responses[i].label == label) return i;
  return std::nullopt;
}

std::optional<int> ExperimentDesign::SessionOf(std::string_view session) const {
  for (int i = 0; i < static_cast<int>(sessions.size()); ++i)
    if (sessions[i].name == session) return i;
  return std::nullopt;
}

namespace {

SessionOrder ParseSessionOrder(const Json& v, std::string_view source) {
  const std::string o = core::StringField(v, source, "order");
  for (const SessionOrder candidate : {SessionOrder::kFixed, SessionOrder::kLatinSquare,
                                       SessionOrder::kWilliams, SessionOrder::kAllPermutations}) {
    if (o == SessionOrderName(candidate)) return candidate;
  }
  core::FieldError(
      source, "order",
      "expected \"fixed\", \"latin_square\", \"williams\" or \"permutations\", got \"" + o + "\"");
}

// The design's single-valued fields (name … break_every), each optional.
void ParseDesignScalars(const Json& json, std::string_view source, ExperimentDesign& d) {
  if (json.contains("name")) d.name = core::StringField(json.at("name"), source, "name");
  if (json.contains("stimulus_set"))
    d.stimulus_set = core::StringField(json.at("stimulus_set"), source, "stimulus_set");
  if (json.contains("container"))
    d.container = core::StringField(json.at("container"), source, "container");
  if (json.contains("language"))
    d.language = core::StringField(json.at("language"), source, "language");
  if (json.contains("seed")) {
    const Json& v = json.at("seed");
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0))
      core::FieldError(source, "seed", "expected a non-negative integer, got " + v.dump());
    d.seed = v.get<std::uint64_t>();
  }
  if (json.contains("order")) d.order = ParseSessionOrder(json.at("order"), source);
  if (json.contains("no_repeat_consecutive")) {
    const Json& v = json.at("no_repeat_consecutive");
    if (!v.is_boolean())
      core::FieldError(source, "no_repeat_consecutive", "expected true or false");
    d.no_repeat_consecutive = v.get<bool>();
  }
  if (json.contains("break_every"))
    d.break_every = static_cast<int>(
        core::IntegerField(json.at("break_every"), source, "break_every", 0, 100000));
}

// "responses": at least two buttons, no two with the same label, key or shown text.
std::vector<ResponseButton> ParseResponses(const Json& json, std::string_view source) {
  if (!json.contains("responses"))
    core::FieldError(source, "responses", "missing (the response buttons)");
  const Json& responses = json.at("responses");
  if (!responses.is_array() || responses.size() < 2)
    core::FieldError(source, "responses", "expected an array of at least 2 buttons");
  std::vector<ResponseButton> buttons;
  std::set<std::string> labels, keys, texts;
  for (std::size_t i = 0; i < responses.size(); ++i) {
    const std::string path = "responses[" + std::to_string(i) + "]";
    const Json& r = responses[i];
    if (!r.is_object())
      core::FieldError(source, path, "expected an object {\"label\", \"key\", \"text\"}");
    core::CheckKnownKeys(r, {"label", "key", "text"}, source, path);
    if (!r.contains("label")) core::FieldError(source, path + ".label", "missing");
    if (!r.contains("key")) core::FieldError(source, path + ".key", "missing");
    ResponseButton b{core::StringField(r.at("label"), source, path + ".label"),
                     core::StringField(r.at("key"), source, path + ".key"), ""};
    b.text = r.contains("text") ? core::StringField(r.at("text"), source, path + ".text") : b.label;
    if (!labels.insert(b.label).second)
      core::FieldError(source, path + ".label", "duplicate label \"" + b.label + "\"");
    if (!keys.insert(b.key).second)
      core::FieldError(source, path + ".key", "duplicate key \"" + b.key + "\"");
    // Two buttons that read alike could not be told apart by the participant.
    if (!texts.insert(b.text).second)
      core::FieldError(source, path + (r.contains("text") ? ".text" : ".label"),
                       "two buttons would show \"" + b.text + "\"");
    buttons.push_back(b);
  }
  return buttons;
}

// One entry of "sessions", at `path`.
SessionSpec ParseSession(const Json& s, std::string_view source, const std::string& path) {
  if (!s.is_object()) core::FieldError(source, path, "expected an object");
  core::CheckKnownKeys(s,
                       {"name", "condition", "conditions", "practice", "blocks", "instructions",
                        "pre_video", "warning"},
                       source, path);
  SessionSpec spec;
  if (!s.contains("name")) core::FieldError(source, path + ".name", "missing");
  spec.name = core::StringField(s.at("name"), source, path + ".name");
  if (s.contains("condition") && s.contains("conditions"))
    core::FieldError(source, path, "give \"condition\" or \"conditions\", not both");
  if (s.contains("conditions")) {
    const Json& list = s.at("conditions");
    if (!list.is_array() || list.empty())
      core::FieldError(source, path + ".conditions",
                       "expected a non-empty array of condition names");
    for (std::size_t k = 0; k < list.size(); ++k)
      spec.conditions.push_back(
          core::StringField(list[k], source, path + ".conditions[" + std::to_string(k) + "]"));
  } else {
    spec.conditions = {s.contains("condition")
                           ? core::StringField(s.at("condition"), source, path + ".condition")
                           : spec.name};
  }
  if (s.contains("practice"))
    spec.practice =
        static_cast<int>(core::IntegerField(s.at("practice"), source, path + ".practice", 0, 1000));
  if (s.contains("blocks"))
    spec.blocks =
        static_cast<int>(core::IntegerField(s.at("blocks"), source, path + ".blocks", 1, 100));
  if (s.contains("instructions"))
    spec.instructions = core::StringField(s.at("instructions"), source, path + ".instructions");
  if (s.contains("pre_video"))
    spec.pre_video = core::StringField(s.at("pre_video"), source, path + ".pre_video");
  if (s.contains("warning"))
    spec.warning = core::StringField(s.at("warning"), source, path + ".warning");
  return spec;
}

// "sessions" into d.sessions: a non-empty array of distinct names (few enough to permute).
void ParseSessions(const Json& json, std::string_view source, ExperimentDesign& d) {
  if (!json.contains("sessions")) core::FieldError(source, "sessions", "missing");
  const Json& sessions = json.at("sessions");
  if (!sessions.is_array() || sessions.empty())
    core::FieldError(source, "sessions", "expected a non-empty array of sessions");
  if (d.order == SessionOrder::kAllPermutations && sessions.size() > kMaxPermutedSessions) {
    core::FieldError(source, "order",
                     core::Format("\"permutations\" of %zu sessions: at most %d (%d! orders)",
                                  sessions.size(), kMaxPermutedSessions, kMaxPermutedSessions));
  }
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    const std::string path = "sessions[" + std::to_string(i) + "]";
    const SessionSpec spec = ParseSession(sessions[i], source, path);
    if (d.SessionOf(spec.name))
      core::FieldError(source, path + ".name", "duplicate session \"" + spec.name + "\"");
    d.sessions.push_back(spec);
  }
}

// "strings": {"<language>": {"<key>": "text"}}, checked and kept as JSON.
Json ParseStrings(const Json& st, std::string_view source) {
  if (!st.is_object())
    core::FieldError(source, "strings", "expected {\"<language>\": {\"<key>\": \"text\"}}");
  for (const auto& [lang, table] : st.items()) {
    if (!table.is_object())
      core::FieldError(source, "strings." + lang, "expected an object of strings");
    for (const auto& [k, v] : table.items())
      if (!v.is_string())
        core::FieldError(source, "strings." + lang + "." + k, "expected a string");
  }
  return st;
}

}  // namespace

ExperimentDesign ParseExperimentDesign(const Json& json, std::string_view source) {
  if (!json.is_object()) core::FieldError(source, "(top level)", "expected a JSON object");
  core::CheckKnownKeys(json,
                       {"name", "stimulus_set", "container", "language", "seed", "order",
                        "no_repeat_consecutive", "break_every", "responses", "sessions", "strings"},
                       source, "");
  ExperimentDesign d;
  ParseDesignScalars(json, source, d);
  d.responses = ParseResponses(json, source);
  ParseSessions(json, source, d);
  if (json.contains("strings")) d.strings = ParseStrings(json.at("strings"), source);
  return d;
}

ExperimentDesign ReadExperimentDesign(const std::filesystem::path& path) {
  const std::string text = core::ReadFile(path);
  return ParseExperimentDesign(core::ParseJson(text, path.string()), path.string());
}

Json ExperimentDesignToJson(const ExperimentDesign& d) {
  Json j;
  j["name"] = d.name;
  j["stimulus_set"] = d.stimulus_set;
  j["container"] = d.container;
  j["language"] = d.language;
  j["seed"] = d.seed;
  j["order"] = SessionOrderName(d.order);
  j["no_repeat_consecutive"] = d.no_repeat_consecutive;
  j["break_every"] = d.break_every;
  j["responses"] = Json::array();
  for (const auto& r : d.responses) j["responses"].push_back(ResponseButtonJson(r));
  j["sessions"] = Json::array();
  for (const auto& s : d.sessions) {
    Json o = {{"name", s.name}};
    if (s.conditions.size() == 1)
      o["condition"] = s.conditions[0];
    else
      o["conditions"] = s.conditions;
    o["practice"] = s.practice;
    if (s.blocks != 1) o["blocks"] = s.blocks;
    if (!s.instructions.empty()) o["instructions"] = s.instructions;
    if (!s.pre_video.empty()) o["pre_video"] = s.pre_video;
    if (!s.warning.empty()) o["warning"] = s.warning;
    j["sessions"].push_back(o);
  }
  j["strings"] = d.strings;
  return j;
}

Json ResponseButtonJson(const ResponseButton& button) {
  return {{"label", button.label}, {"key", button.key}, {"text", button.text}};
}

Json ExperimentOneJson() {
  // Thesis section 5.3: the 10 consonants of the French inventory used there, in
  // SAMPA (the code the log keeps); the buttons show the French letter that spells each (j for
  // /Z/, r for /R/), which is also its key on a French keyboard.
  Json responses = Json::array();
  const char* labels[] = {"b", "d", "g", "v", "z", "Z", "R", "l", "m", "n"};
  const char* letters[] = {"b", "d", "g", "v", "z", "j", "r", "l", "m", "n"};
  for (int i = 0; i < 10; ++i)
    responses.push_back({{"label", labels[i]}, {"key", letters[i]}, {"text", letters[i]}});
  return Json{{"name", "experiment-I"},
              {"stimulus_set", "stimuli"},
              {"container", "mp4"},
              {"language", "fr"},
              {"seed", core::kDefaultSeed},
              {"order", "fixed"},
              {"no_repeat_consecutive", true},
              {"break_every", 0},
              {"responses", responses},
              {"sessions", Json::array({{{"name", "nil"},
                                         {"condition", "nil"},
                                         {"practice", 4},
                                         {"instructions", "instructions_nil"}},
                                        {{"name", "natural"},
                                         {"condition", "natural"},
                                         {"practice", 4},
                                         {"instructions", "instructions_natural"}},
                                        {{"name", "plf"},
                                         {"condition", "plf"},
                                         {"practice", 4},
                                         {"instructions", "instructions_plf"},
                                         {"pre_video", "crossfade-natural-plf.mp4"},
                                         {"warning", "warning_plf"}}})}};
}

Json ExperimentTwoJson(const std::vector<std::string>& conditions) {
  Json j = ExperimentOneJson();
  j["name"] = "experiment-II";
  j["break_every"] = 50;
  j["sessions"] = Json::array({{{"name", "plf"},
                                {"conditions", conditions},
                                {"practice", 4},
                                {"instructions", "instructions_plf"}}});
  return j;
}

StimulusSet ReadStimulusSet(const std::filesystem::path& root, std::string_view container) {
  const std::filesystem::path path = root / "manifest.json";
  const std::string source = path.string();
  const Json json = core::ParseJson(core::ReadFile(path), source);
  if (!json.is_object() || !json.contains("files") || !json["files"].is_array())
    core::FieldError(source, "files",
                     "expected the array of the set's files (a manifest of plavis stimuli build)");
  StimulusSet set;
  set.root = root;
  const Json& files = json["files"];
  for (std::size_t i = 0; i < files.size(); ++i) {
    const Json& f = files[i];
    const std::string path_i = "files[" + std::to_string(i) + "]";
    if (!f.is_object()) core::FieldError(source, path_i, "expected an object");
    auto str = [&](const char* key) {
      if (!f.contains(key)) core::FieldError(source, path_i + "." + key, "missing");
      return core::StringField(f.at(key), source, path_i + "." + key, /*allow_empty=*/true);
    };
    if (str("container") != container) continue;
    Stimulus s;
    s.file = str("file");
    s.id = str("id");
    s.condition = str("condition");
    s.vowel = str("vowel");
    s.audio_consonant = str("audio_consonant");
    s.video_consonant = str("video_consonant");
    if (!f.contains("snr_db") || !f["snr_db"].is_number())
      core::FieldError(source, path_i + ".snr_db", "expected a number of dB");
    s.snr_db = f["snr_db"].get<double>();
    if (s.file.empty() || s.file.find("..") != std::string::npos || s.file.front() == '/')
      core::FieldError(source, path_i + ".file",
                       "expected a relative path inside the set, got \"" + s.file + "\"");
    set.stimuli.push_back(std::move(s));
  }
  if (json.contains("crossfade") && json["crossfade"].is_object() &&
      json["crossfade"].contains(std::string(container))) {
    const Json& c = json["crossfade"][std::string(container)];
    if (c.is_object() && c.contains("file") && c["file"].is_string())
      set.crossfade = c["file"].get<std::string>();
  }
  if (set.stimuli.empty())
    core::FieldError(source, "files", "no file with container \"" + std::string(container) + "\"");
  return set;
}

void CheckDesignAgainstSet(const ExperimentDesign& design, const StimulusSet& set,
                           std::string_view source) {
  for (std::size_t i = 0; i < design.sessions.size(); ++i) {
    const SessionSpec& s = design.sessions[i];
    const std::string path = "sessions[" + std::to_string(i) + "]";
    for (std::size_t k = 0; k < s.conditions.size(); ++k) {
      const std::string& condition = s.conditions[k];
      const bool any = std::any_of(set.stimuli.begin(), set.stimuli.end(),
                                   [&](const Stimulus& x) { return x.condition == condition; });
      if (!any) {
        std::set<std::string> conditions;
        for (const auto& x : set.stimuli) conditions.insert(x.condition);
        std::string list;
        for (const auto& c : conditions) list += (list.empty() ? "" : ", ") + c;
        core::FieldError(
            source,
            path + (s.conditions.size() == 1 ? ".condition"
                                             : ".conditions[" + std::to_string(k) + "]"),
            "no stimulus of condition \"" + condition + "\" in " + set.root.string() +
                " (conditions: " + list + ")");
      }
    }
    if (!s.pre_video.empty() &&
        (s.pre_video.find("..") != std::string::npos || s.pre_video.front() == '/' ||
         !std::filesystem::is_regular_file(set.root / s.pre_video)))
      core::FieldError(source, path + ".pre_video",
                       "expected a file of the stimulus set, \"" +
                           (set.root / s.pre_video).string() + "\" does not exist");
  }
}

std::uint64_t ParticipantSeed(std::uint64_t design_seed, int index) {
  return core::SplitMix64(design_seed ^
                          core::SplitMix64(static_cast<std::uint64_t>(index) + core::kGoldenGamma));
}

const char* SessionOrderName(SessionOrder order) {
  switch (order) {
    case SessionOrder::kFixed:
      return "fixed";
    case SessionOrder::kLatinSquare:
      return "latin_square";
    case SessionOrder::kWilliams:
      return "williams";
    case SessionOrder::kAllPermutations:
      return "permutations";
  }
  return "fixed";
}

std::vector<std::vector<int>> WilliamsOrders(int n) {
  if (n < 1) throw core::InputError("Williams design: expected at least one session");
  // The first row 0, 1, n − 1, 2, n − 2, …: its successive differences are 1, −2, 3, −4, …
  // (mod n), all different, which is what balances the carry-over.
  std::vector<int> first(n);
  for (int j = 0, low = 1, high = n - 1; j < n; ++j) {
    if (j == 0)
      first[j] = 0;
    else if (j % 2 == 1)
      first[j] = low++;
    else
      first[j] = high--;
  }
  std::vector<std::vector<int>> rows;
  for (int i = 0; i < n; ++i) {
    std::vector<int> row(n);
    for (int j = 0; j < n; ++j) row[j] = (first[j] + i) % n;
    rows.push_back(row);
  }
  if (n % 2 == 1) {
    for (int i = 0; i < n; ++i) rows.emplace_back(rows[i].rbegin(), rows[i].rend());
  }
  return rows;
}

std::vector<int> SessionOrderFor(const ExperimentDesign& design, int index) {
  const int n = static_cast<int>(design.sessions.size());
  std::vector<int> order(n);
  for (int k = 0; k < n; ++k) order[k] = k;
  const auto wrap = [index](long long count) {
    return static_cast<long long>(((index - 1) % count + count) % count);
  };
  switch (design.order) {
    case SessionOrder::kFixed:
      break;
    case SessionOrder::kLatinSquare: {
      const long long shift = wrap(n);
      for (int k = 0; k < n; ++k) order[k] = static_cast<int>((k + shift) % n);
      break;
    }
    case SessionOrder::kWilliams: {
      const std::vector<std::vector<int>> rows = WilliamsOrders(n);
      return rows[static_cast<std::size_t>(wrap(static_cast<long long>(rows.size())))];
    }
    case SessionOrder::kAllPermutations: {
      long long count = 1;
      for (int k = 2; k <= n; ++k) count *= k;
      for (long long r = wrap(count); r > 0; --r) std::next_permutation(order.begin(), order.end());
      break;
    }
  }
  return order;
}

std::vector<PlannedTrial> PlanParticipant(const ExperimentDesign& design, const StimulusSet& set,
                                          int index) {
  core::Rng rng(ParticipantSeed(design.seed, index));
  std::vector<PlannedTrial> plan;
  const std::vector<int> order = SessionOrderFor(design, index);
  int prev = -1;        // the previous trial's stimulus, across sessions too
  int first_block = 0;  // the block number of the session's first block
  for (int rank = 0; rank < static_cast<int>(order.size()); ++rank) {
    const SessionSpec& s = design.sessions[order[rank]];
    std::vector<int> pool;
    for (int i = 0; i < static_cast<int>(set.stimuli.size()); ++i)
      if (std::find(s.conditions.begin(), s.conditions.end(), set.stimuli[i].condition) !=
          s.conditions.end())
        pool.push_back(i);
    if (pool.empty())
      throw core::InputError("session \"" + s.name + "\": no stimulus of its conditions");
    std::vector<int> drawn;
    bool ok = false;
    for (int attempt = 0; attempt < 1000 && !ok; ++attempt) {
      drawn.clear();
      int p = prev;
      ok = DrawSequence(rng, pool, s.practice, design.no_repeat_consecutive, set, &p, &drawn) &&
           DrawSequence(rng, pool, static_cast<int>(pool.size()), design.no_repeat_consecutive, set,
                        &p, &drawn);
      if (ok) prev = p;
    }
    if (!ok)
      throw core::InputError("session \"" + s.name + "\": no order of its " +
                             std::to_string(pool.size()) +
                             " stimuli avoids identical consecutive stimuli "
                             "(no_repeat_consecutive); add stimuli or set it to false");
    const int scored = static_cast<int>(drawn.size()) - s.practice;
    for (int t = 0; t < static_cast<int>(drawn.size()); ++t) {
      PlannedTrial trial;
      trial.position = static_cast<int>(plan.size());
      trial.session_index = order[rank];
      // Scored trial u of n falls in block ⌊u · blocks / n⌋; practice in the first block.
      const int u = t - s.practice;
      trial.block = first_block + (u <= 0 || scored <= 0 ? 0 : u * s.blocks / scored);
      trial.trial = t;
      trial.practice = t < s.practice;
      trial.stimulus = set.stimuli[drawn[t]];
      plan.push_back(std::move(trial));
    }
    first_block += s.blocks;
  }
  return plan;
}

}  // namespace plavis::experiment
