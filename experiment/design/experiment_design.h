#pragma once
// The design of a perceptual experiment (docs/EXPERIMENT.md; thesis chapter 5: sessions nil →
// natural → plf, familiarisation, forced choice among the consonant buttons) and the plan of trials
// drawn once per participant. The JSON format is docs/EXPERIMENT.md ("experiment.json").

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/json.h"
#include "core/random.h"

namespace plavis::experiment {

/// A response button: its code, stored in the log (a SAMPA consonant: "Z"), the text the
/// participant reads on it (an orthographic letter: "j"; a key of the page's strings is looked up
/// per language) and its keyboard key. A design without "text" shows the code.
struct ResponseButton {
  std::string label;
  std::string key;
  std::string text;  ///< never empty once parsed: the label when the design gives none
};

/// One session: which conditions' stimuli (one for experiment I's sessions, several mixed for
/// experiment II's single session), how many practice trials, and the string keys of what is
/// shown before it.
struct SessionSpec {
  std::string name;
  std::vector<std::string> conditions;  ///< JSON "condition": "nil" or "conditions": [...]
  int practice = 0;                     ///< familiarisation trials before the scored ones
  std::string instructions;             ///< string key ("instructions_nil"); empty = none
  std::string pre_video;                ///< file of the stimulus set shown first; empty = none
  std::string warning;                  ///< string key; empty = none
  /// The session's scored trials split into this many consecutive blocks of near-equal size
  /// (the practice trials belong to the first); a break screen between blocks.
  int blocks = 1;
};

/// How sessions are ordered across participants. The thesis's procedure is kFixed: its three
/// sessions come in turn, nil, natural, then plf, introduced by the natural → plf cross-fade
/// (section 5.4). To counterbalance, kWilliams balances first-order carry-over too.
enum class SessionOrder {
  kFixed,        ///< the order of the design for everyone
  kLatinSquare,  ///< rotated by the participant index (participant k starts with session k mod n)
  /// A Williams design (Williams 1949): n orders for an even n, 2n for an odd n, in which each
  /// session is at each position equally often and each session follows each other session
  /// equally often (balanced for first-order carry-over); participant k takes order (k − 1)
  /// mod the number of orders (WilliamsOrders).
  kWilliams,
  /// Every permutation of the sessions, in lexicographic order; participant k takes
  /// permutation (k − 1) mod n! (at most kMaxPermutedSessions sessions).
  kAllPermutations,
};
inline constexpr int kMaxPermutedSessions = 8;
/// "fixed", "latin_square", "williams", "permutations".
const char* SessionOrderName(SessionOrder order);

/// The orders of a Williams design of n sessions (n ≥ 1): row i of the first square is
/// (f_j + i) mod n with f = 0, 1, n − 1, 2, n − 2, …; for an odd n the mirror image of each
/// row follows (rows n … 2n − 1).
std::vector<std::vector<int>> WilliamsOrders(int n);

/// The parsed experiment.json. Defaults are those of the thesis's experiment I.
struct ExperimentDesign {
  std::string name = "experiment";
  std::string stimulus_set = "stimuli";  ///< folder relative to the experiment folder
  std::string container = "mp4";         ///< which files of the manifest to serve
  std::string language = "fr";           ///< default language of the participant texts
  std::uint64_t seed = core::kDefaultSeed;
  SessionOrder order = SessionOrder::kFixed;
  bool no_repeat_consecutive = true;
  int break_every = 0;  ///< a break screen every N answered trials; 0 = none
  std::vector<ResponseButton> responses;
  std::vector<SessionSpec> sessions;
  core::Json strings = core::Json::object();  ///< per-language overrides {"fr": {...}}

  /// The index of the button whose label is `label`, or nullopt.
  std::optional<int> ButtonOf(std::string_view label) const;
  /// The index of the session named `name`, or nullopt.
  std::optional<int> SessionOf(std::string_view name) const;
};

/// Parses an experiment.json object. Throws core::InputError naming `source` and the key
/// ("sessions[2].practice") and what was expected. Unknown keys are refused (a typo would
/// otherwise silently fall back to a default).
ExperimentDesign ParseExperimentDesign(const core::Json& json, std::string_view source);
/// Reads and parses a file (errors name the file).
ExperimentDesign ReadExperimentDesign(const std::filesystem::path& path);
/// The design as JSON (every default filled in, a button's text too), parseable again.
core::Json ExperimentDesignToJson(const ExperimentDesign& design);
/// A button as the design and the server's API write it: {"label", "key", "text"}.
core::Json ResponseButtonJson(const ResponseButton& button);
/// The thesis's experiment I (section 5.4): the 10 consonants b d g v z Z R l m n, sessions nil,
/// natural, plf with 4 practice trials each, the cross-fade before plf.
core::Json ExperimentOneJson();
/// The thesis's experiment II (section 5.5): one session mixing the point-light
/// conditions `conditions` (ground truth and trackers) in a random order, 4 practice trials,
/// a break every 50 trials.
core::Json ExperimentTwoJson(const std::vector<std::string>& conditions = {"ground_truth"});

/// A stimulus of the set: the manifest columns the runner uses and copies into the log.
struct Stimulus {
  std::string file;  ///< relative to the stimulus set ("nil/nil_aba_snr-24.mp4")
  std::string id;
  std::string condition;
  std::string vowel;
  std::string audio_consonant;
  std::string video_consonant;
  double snr_db = 0;
};

/// The files of a stimulus set built by `plavis stimuli build` (docs/STIMULI.md "The
/// manifest") in one container.
struct StimulusSet {
  std::filesystem::path root;
  std::vector<Stimulus> stimuli;  ///< the manifest's order
  std::string crossfade;          ///< the manifest's cross-fade file, if any
};

/// Reads `<root>/manifest.json` and keeps the rows whose container is `container`. Throws
/// InputError naming the manifest and the row/key when a needed field is missing or mistyped.
StimulusSet ReadStimulusSet(const std::filesystem::path& root, std::string_view container);

/// Checks a design against its stimulus set: every session's condition has stimuli, every
/// pre_video is a file of the set, every response label is used as is. Throws InputError.
void CheckDesignAgainstSet(const ExperimentDesign& design, const StimulusSet& set,
                           std::string_view source);

/// One planned trial of a participant.
struct PlannedTrial {
  int position = 0;       ///< 0-based over the participant's whole plan (the answering order)
  int session_index = 0;  ///< index of the session in the design
  /// 0-based block in this participant's sequence: sessions in their order, each split into
  /// its `blocks` (with one block per session, the rank of the session in the order).
  int block = 0;
  int trial = 0;  ///< 0-based within the session: practice first, then scored trials
  bool practice = false;
  Stimulus stimulus;
};

/// The seed of participant `index`'s plan: SplitMix64 of the design seed and the index, so that
/// nearby indices give unrelated streams (the contract's "hash(design seed, participant index)").
std::uint64_t ParticipantSeed(std::uint64_t design_seed, int index);

/// The order of the design's sessions for participant `index` (1-based, as p0001): fixed, the
/// Latin-square rotation starting with session (index − 1) mod n, the Williams design's order
/// (index − 1) mod its count, or permutation (index − 1) mod n!.
std::vector<int> SessionOrderFor(const ExperimentDesign& design, int index);

/// Draws the whole plan of participant `index` (1-based) with core::Rng seeded by
/// ParticipantSeed: per session in SessionOrderFor's order, `practice` trials drawn from the
/// session's conditions without replacement (the pool refilled when exhausted), then every
/// stimulus of the conditions once, in random order. With no_repeat_consecutive, each draw is
/// uniform among the remaining stimuli other than the previous one (a dead end restarts the
/// session, up to 1000 times, then throws InputError: the session has too few distinct stimuli).
std::vector<PlannedTrial> PlanParticipant(const ExperimentDesign& design, const StimulusSet& set,
                                          int index);

}  // namespace plavis::experiment
