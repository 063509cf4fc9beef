#pragma once
// `plavis tracking optimisers`: the tracker's optimiser study (docs/TRACKING.md, "The optimiser
// study"): the same held-out visemes and sentences as `plavis tracking study`, tracked with
// Nelder-Mead (the thesis's, section 3.4.1) and with Levenberg-Marquardt (MINPACK's, by Eigen, on
// the residual vector whose squared norm is ε²: frame_cost.h) for the kinds each applies to, and
// compared in evaluations per frame, time per frame and accuracy (3D RMS against the truth).
//
// OUT/ (written atomically; docs/TRACKING.md "The optimiser study", docs/FORMATS.md):
//   optimisers.json, optimisers.tsv (the table), optimisers.svg (the figure)
//   session/, model/                       (only when the study filmed and built them)
//   visemes/<look>/...                     as the tracking study's, one track per kind-optimiser
//   sentences/<look>/<NN>/                 the take, <kind>-<optimiser>.tsv, eval/

#include <filesystem>
#include <string>
#include <vector>

#include "core/json.h"
#include "corpora/study/study_options.h"
#include "tracker/track/track_video.h"

namespace plavis::study {

struct OptimiserStudyOptions {
  std::filesystem::path out;
  std::filesystem::path session, model;  ///< both or neither (StudyOptions)
  std::vector<std::string> looks = AllLooks();
  /// The local models, which both optimisers fit; a texture kind given here is tracked by
  /// Nelder-Mead alone (a baseline row).
  std::vector<tracker::AppearanceKind> kinds = {tracker::AppearanceKind::kLaLin,
                                                tracker::AppearanceKind::kLaCst};
  int sentences = 10;
  int threads = 2;
  bool quick = false;  ///< 2 sentences, the first look (tests)
  bool quiet = false;
  /// The tracker's search around either optimiser (StudyOptions::search).
  tracker::SearchOptions search;
  /// The tracking study's options with these values (their Check and Effective apply).
  StudyOptions AsStudyOptions() const;
};

/// The optimisers compared, in the table's order.
std::vector<tracker::Optimiser> StudiedOptimisers();

/// Runs the study into options.out and returns optimisers.json's document. Throws
/// core::InputError for bad options (naming --out, --looks, --kinds, --sentences, --threads,
/// --model/--session) or what recording, tracking and evaluation throw; nothing is left in
/// options.out then.
core::Json RunOptimiserStudy(const OptimiserStudyOptions& options);

/// The comparison of the study document's "visemes" and "sentences" (rows per look, material,
/// kind and optimiser; the verdict). Exposed for the tests.
core::Json CompareOptimisers(const core::Json& study);

/// optimisers.tsv: one row per entry of comparison["rows"].
std::string OptimiserTable(const core::Json& comparison);

/// optimisers.svg: evaluations per frame, time per frame and median 3D RMS (sentences), and
/// the held-out visemes' median 3D RMS with the pose known, per look and kind, one marker per
/// optimiser, the neutral-posture baseline as a dashed line on the error panels.
std::string OptimiserFigure(const core::Json& comparison);

}  // namespace plavis::study
