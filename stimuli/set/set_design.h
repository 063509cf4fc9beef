#pragma once
// A stimulus-set design (docs/STIMULI.md, "Design"): which tokens, SNRs, visual conditions and
// McGurk pairs to build, how to mix the noise and how to encode. The default is the thesis's
// experiment I (thesis section 5.4.1.1): V in {a, i, u} × C in {b d g v z Z R l m n} × SNR in
// {-24, -18, -12, -6, 0, +6} dB + the McGurk stimulus (audio [aba] on video [aga]) at each SNR,
// i.e. 186 stimuli for each of the visual conditions nil, natural and plf.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/json.h"
#include "core/random.h"
#include "stimuli/audio/level_policy.h"
#include "stimuli/audio/noise_kind.h"
#include "stimuli/av/container.h"

namespace plavis::stimuli {

/// How the audio of a McGurk stimulus is aligned on its video (the thesis: "carefully aligned").
enum class McGurkAlignment {
  kRelease,     ///< end of the consonant's label = onset of the second vowel, from the labels
  kVowelOnset,  ///< onset of the first vowel, from the labels
  kEnvelope,    ///< the envelope's rise after the consonant's minimum (no labels needed)
};

/// The consonant of a VCV token ("aZa" → "Z") and its vowel.
struct VcvParts {
  std::string vowel, consonant;
};

struct McGurkPair {
  std::string audio_token;  ///< e.g. "aba"
  std::string video_token;  ///< e.g. "aga"
  VcvParts audio, video;    ///< filled in by ParseDesign
};

/// One visual condition. `nil` (audio only: WAV and a video of a neutral still frame),
/// `natural` (the speaker's own video), `plf` (point-light face from the ground-truth
/// trajectories), or a point-light condition animated from trajectory files (experiment II).
struct ConditionSpec {
  std::string name;
  enum class Kind { kNil, kNatural, kPointLight } kind = Kind::kPointLight;
  /// For point-light conditions from files: a path pattern with "{token}" (relative paths are
  /// taken from the design file's folder). Empty: the ground truth (model inverted on the
  /// speaker's 3D points, section 4.1.2.1).
  std::string trajectories;
};

struct NoiseSpec {
  NoiseKind kind = NoiseKind::kWhite;  ///< "white" | "speech-shaped" (NoiseKindName)
  /// Which level is constant: "speech" | "noise" | "mixture" (LevelPolicyName).
  LevelPolicy level_policy = LevelPolicy::kSpeechConstant;
  double level_dbfs =
      -40;  ///< RMS of that constant level (−40: −24 dB SNR noise peaks stay below full scale)
  double lead_in_s =
      0.1;  ///< noise (and rest posture) before the recording (which has its own silence)
  double lead_out_s = 0.1;  ///< after
  double ramp_s = 0.05;     ///< raised-cosine fade of the mixture's ends
};

struct StimulusDesign {
  std::string name = "experiment-I";
  std::uint64_t seed = core::kDefaultSeed;
  std::vector<std::string> vowels = {"a", "i", "u"};
  std::vector<std::string> consonants = {"b", "d", "g", "v", "z", "Z", "R", "l", "m", "n"};
  std::vector<double> snr_db = {-24, -18, -12, -6, 0, 6};
  std::vector<ConditionSpec> conditions;  ///< default: nil, natural, plf
  std::vector<McGurkPair> mcgurk = {{"aba", "aga", {}, {}}};
  McGurkAlignment mcgurk_alignment = McGurkAlignment::kRelease;
  /// Audio lead (−) or lag (+) relative to the aligned position, ms: one McGurk stimulus per
  /// value (the thesis: 0; an asynchrony sweep e.g. −30 … +170).
  std::vector<double> mcgurk_asynchrony_ms = {0};
  NoiseSpec noise;
  std::vector<Container> containers = {Container::kMp4};  ///< mp4 and/or webm (ContainerName)
  double fps = 50;  ///< frame rate of the point-light and nil videos (the trajectories' 50 Hz)
  /// Frame rate of the natural video: 25 Hz as the thesis's recordings (section 5.4.1.2); must
  /// divide `fps`, so that every condition's video lasts the same whole number of frames.
  double natural_fps = 25;
  bool crossfade = true;  ///< the natural → plf video shown before plf
  std::string crossfade_token = "aba";
  /// Where relative paths of the design (trajectory patterns) are resolved.
  std::filesystem::path base_dir;

  /// Tokens ("aba", ...) of the congruent stimuli, in design order.
  std::vector<std::string> Tokens() const;
  /// Every token whose recording is needed (congruent, McGurk sources, cross-fade).
  std::vector<std::string> NeededTokens() const;
};

/// The design's JSON (docs/STIMULI.md). Unknown keys, bad types, an SNR outside ±60 dB, an
/// unknown vowel/consonant (not in `known_phonemes`, SAMPA), an unknown condition or container:
/// InputError naming `source` and the key.
StimulusDesign ParseDesign(const core::Json& json, std::string_view source,
                           const std::vector<std::string>& known_phonemes);
StimulusDesign ReadDesign(const std::filesystem::path& path,
                          const std::vector<std::string>& known_phonemes);
/// The thesis's experiment I and experiment II (ground truth only: the trackers' conditions
/// need trajectory files) as JSON documents — the shipped examples.
core::Json ExperimentOneDesign();
core::Json ExperimentTwoDesign();
/// The small variant of `design` for tests and demos (`plavis stimuli build --quick`): its
/// name + " (quick)", the vowel a, the consonants b and g, the SNRs −6 and +6 dB; its
/// conditions, McGurk pairs, asynchronies, noise and containers unchanged.
StimulusDesign QuickDesign(StimulusDesign design);
/// The design back as JSON (written next to the set, with every default filled in).
core::Json DesignToJson(const StimulusDesign& design);

/// One stimulus of the set: what the manifest lists and the builder makes.
struct PlannedStimulus {
  std::string id;           ///< unique, e.g. "plf_aba_snr-24" (file name stem)
  std::string condition;    ///< visual condition
  std::string audio_token;  ///< token whose audio is heard
  std::string video_token;  ///< token whose video is seen (= audio_token when congruent)
  std::string vowel;        ///< context vowel
  std::string audio_consonant, video_consonant;
  double snr_db = 0;
  bool mcgurk = false;
  double asynchrony_ms = 0;      ///< McGurk only
  std::uint64_t noise_seed = 0;  ///< from the design's seed, the audio token and the SNR
};

/// Every stimulus of the design, per condition in design order: tokens × SNR, then the McGurk
/// stimuli × asynchronies × SNR. The noise of a given (audio token, SNR, asynchrony) is the same
/// in every visual condition, so conditions differ only by what is seen.
std::vector<PlannedStimulus> PlanStimuli(const StimulusDesign& design);

/// Splits a VCV token into its vowel and consonant; InputError if it is not V C V.
VcvParts SplitVcv(std::string_view token, const std::vector<std::string>& known_phonemes);

}  // namespace plavis::stimuli
