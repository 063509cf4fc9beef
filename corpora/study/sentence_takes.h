#pragma once
// Sentences (thesis 4.2.2, fig. 4.3-4.6): each of the first N of the 77 sentences recorded by
// the virtual speaker in one look (speaker::WriteTake, what `plavis speaker record --sentence
// N --look L` writes), tracked with every appearance model (tracker::TrackVideo, what `plavis
// track TAKE/natural.mp4 --start-time t0_s` runs) and evaluated against the take's ground truth
// with its labels (tracker::RunEvaluation, what `plavis evaluate` runs). Parallel over
// sentences: each worker thread has its own renderer (the look's VirtualRecordings keeps one
// per thread), tracker and evaluation; what they share is immutable (the speaker, the shape
// model, the mesh) or locked (the speech cache).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/json.h"
#include "corpora/speaker/head_motion.h"
#include "corpora/speaker/speaker_recordings.h"
#include "corpora/study/study_material.h"
#include "tracker/track/track_video.h"

namespace plavis::study {

/// One tracking run of one take.
struct TrackRun {
  std::string kind;  ///< the track's name (TrackVariant::name): the kind, or kind-optimiser
  int frames = 0;
  double seconds = 0;  ///< end to end (decoding, filtering, fitting), TrackResult::seconds
  std::vector<int> evaluations;  ///< per frame
  int frames_at_budget = 0;
  double cost_median = 0;
};

/// One sentence of one look: its take, its tracks and their evaluation.
struct SentenceRun {
  int id = 0;  ///< 1 … 77
  std::string text;
  std::filesystem::path folder;  ///< the take (STUDY/sentences/<look>/<NN>)
  int frames = 0;
  double duration_s = 0;         ///< of the speech
  double t0_s = 0;               ///< the take's first frame on the speech clock (take.json)
  double record_seconds = 0;     ///< WriteTake's wall time
  std::vector<TrackRun> tracks;  ///< in the order of TrackVariants(kinds, optimisers)
  core::Json evaluation;         ///< evaluation.json (paths relative to the study folder)
};

struct SentenceStudyRequest {
  StudyMaterial material;
  std::string look;
  std::vector<tracker::AppearanceKind> kinds;
  std::vector<int> sentences;  ///< ids 1 … 77
  std::filesystem::path out;   ///< this look's folder (STUDY/sentences/<look>)
  std::filesystem::path root;  ///< the study folder
  int threads = 2;
  bool quiet = false;
  /// The optimisers each kind is tracked with (track_variant.h: the tracks are named by the
  /// kind alone with the default {nelder-mead}, else "<kind>-<optimiser>").
  std::vector<tracker::Optimiser> optimisers = {tracker::Optimiser::kNelderMead};
  /// How the tracker searches (its starts, pre-fit, coarse-to-fine and restarts): `plavis
  /// track`'s defaults unless the study is told otherwise.
  tracker::SearchOptions search = {};
};

/// The look's recordings: the virtual speaker filmed by that look's tracking camera, its ground
/// truth inverted with the model of `model_dir` (as `plavis speaker record --model MODEL --look
/// L`), with `head_motion` over each take (none: the head rest). Throws core::InputError naming
/// `look` when it is not a look, or what loading the model throws.
std::unique_ptr<speaker::VirtualRecordings> MakeLookRecordings(
    const std::filesystem::path& model_dir, const std::string& look,
    const speaker::HeadMotionOptions& head_motion = {});

/// t0_s of a take's take.json (its first frame on the speech clock). Throws core::InputError
/// naming the file when it has none.
double ReadTakeStart(const std::filesystem::path& take_json);

/// Records, tracks and evaluates every sentence of the request into out/<NN>/ (the take's
/// files, <track>.tsv per kind and optimiser, eval/evaluation.{json,html}). Progress on stderr
/// unless quiet.
/// Throws what the recording, the tracker or the evaluation throws (the first failure).
std::vector<SentenceRun> RunSentences(const SentenceStudyRequest& request);

}  // namespace plavis::study
