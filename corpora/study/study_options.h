#pragma once
// The settings of `plavis tracking study` (thesis chapter 4 on the virtual speaker): which
// looks, appearance models and sentences, where the material comes from, and how many threads.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "tracker/appearance/appearance_model.h"
#include "tracker/track/track_video.h"

namespace plavis::study {

/// Both looks of the thesis (section 2.2.1), in the order of the session's folders.
std::vector<std::string> AllLooks();
/// The four appearance models (section 2.4) in the thesis's expected ranking, best first.
std::vector<tracker::AppearanceKind> AllKinds();

struct StudyOptions {
  std::filesystem::path out;  ///< the study folder (written atomically)
  /// An existing session and model (both or neither). Neither: the default session of the
  /// virtual studio is filmed, and the model built, into the study folder.
  std::filesystem::path session, model;
  std::vector<std::string> looks = AllLooks();
  std::vector<tracker::AppearanceKind> kinds = AllKinds();
  /// The first `sentences` of the thesis's 77 (appendix; thesis 4.2.2 tracks all of them).
  int sentences = 10;
  int threads = 2;  ///< worker threads over sentences and visemes
  /// How the tracker searches on the sentences and on the visemes with the pose estimated
  /// (`plavis track`'s --prediction, --rigid-prefit, --coarse-scales, --first-frame-restarts,
  /// --restarts); its defaults unless told otherwise.
  tracker::SearchOptions search;
  /// The tests' and the demo's variant: 2 sentences, the first look only, every kind.
  bool quick = false;
  bool quiet = false;
  /// Throws core::InputError naming the option (--out, --model, --session, --looks, --kinds,
  /// --sentences, --threads) and what is expected.
  void Check() const;
  /// These options with --quick applied (2 sentences, the first look).
  StudyOptions Effective() const;
};

/// "beads,teleconference" → the looks, in the order given, without repeats. Throws
/// core::InputError naming `option` for an empty list or an unknown look.
std::vector<std::string> ParseLooks(std::string_view list, std::string_view option = "--looks");
/// "tex_lin,la_lin" → the kinds, in the order given, without repeats.
std::vector<tracker::AppearanceKind> ParseKinds(std::string_view list,
                                                std::string_view option = "--kinds");
/// "N" (1 … 77) or "all" (77). Throws core::InputError naming `option` otherwise.
int ParseSentenceCount(std::string_view text, std::string_view option = "--sentences");

/// The number of the thesis's sentences (appendix).
inline constexpr int kThesisSentenceCount = 77;

}  // namespace plavis::study
