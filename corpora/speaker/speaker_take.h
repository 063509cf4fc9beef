#pragma once
// One take of the virtual speaker as a lab would hand it to the tracker (`plavis speaker
// record`, docs/SPEAKER.md "A take"): the speech and its labels, the natural video filmed by the
// take's tracking camera at the take's frame rate, that camera's calibration images (the
// calibration object filmed by it, with the object's known bead positions), and the ground truth
// (the learned model inverted on the world's 3D points, in the world frame). The folder is
// documented in docs/FORMATS.md ("An utterance").

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/random.h"
#include "corpora/speaker/speaker_recordings.h"

namespace plavis::speaker {

struct TakeOptions {
  /// A VCV logatome in SAMPA ("aba") or, with a space, a French sentence.
  std::string token = "aba";
  /// 1 … 77 when the token is the thesis's sentence of that number (corpora/data), else 0.
  int sentence = 0;
  double fps = 50;       ///< frames per second of ground_truth.tsv AND natural.mp4 (1 … 120)
  double lead_s = 0.25;  ///< silence filmed before and after the speech (0 … 5 s)
  /// The calibration: the session's object (MakeCalibrationObject with these), labelled with
  /// this noise (σ per image coordinate, px) from the take's own seed.
  int calibration_beads = 40;
  std::uint64_t calibration_seed = core::kDefaultSeed;
  double label_noise_px = 0.25;
  bool video = true;   ///< write natural.mp4 (false: everything else only)
  void Check() const;  ///< throws InputError naming the option (--fps, --lead, ...)
};

/// What was written.
struct TakeSummary {
  double duration_s = 0;  ///< of the speech
  int frames = 0;         ///< of ground_truth.tsv and natural.mp4
  double worst_inversion_rms_mm = 0;
  int calibration_labels = 0;  ///< beads labelled in the calibration image
  double seconds = 0;          ///< wall time of the whole take
};

/// Records `options.token` with `source` (its natural options give the look; its head motion
/// the pose over the take) into `dir`, atomically: speech.wav, speech.TextGrid,
/// ground_truth.tsv, natural.mp4 (frame k at speech time −lead + k / fps, the same instants as
/// the rows of ground_truth.tsv), calibration/{object,labels}.tsv + image.png,
/// truth/camera.tsv and take.json. Shows progress on stderr unless quiet.
TakeSummary WriteTake(VirtualRecordings& source, const TakeOptions& options,
                      const std::filesystem::path& dir, bool quiet = false);

/// What RecordTake recorded: the options as used (the token resolved) and WriteTake's summary.
struct RecordedTake {
  TakeOptions take;
  TakeSummary summary;
};

/// `plavis speaker record`: `take` (its token replaced by the text of thesis sentence
/// `take.sentence` when that is not 0) checked, then `recording.head_motion` checked, both
/// before anything is built (InputError naming the option); the model of `model_dir`
/// (LoadOrBuildSpeakerModel: empty = the virtual speaker's default model) loaded or built; the
/// take written into `dir` by WriteTake with the virtual speaker's recordings in `recording`'s
/// look and head motion.
RecordedTake RecordTake(TakeOptions take, const RecordingOptions& recording,
                        const std::filesystem::path& model_dir, const std::filesystem::path& dir,
                        bool quiet = false);

}  // namespace plavis::speaker
