#pragma once
// Held-out visemes (thesis 4.2.1 and 4.3.1, fig. 4.1, 4.2, 4.7, 4.8): every viseme image that
// the appearance models were not trained on (split = test in MODEL/appearance/<look>/
// training.tsv, 20 % of the visemes) fitted alone from the neutral posture, with each
// appearance model; the error is the 3D RMS over all model points against that viseme's
// inverted α (training.tsv: the shape model inverted on its triangulated points, the ground
// truth of visemes), beside the neutral-posture baseline and the modelling error (the
// inversion's residual rms_mm).
// Two protocols:
//  - known pose (the thesis's: "l'estimation n'a porté que sur les seuls paramètres
//    articulatoires"): α alone, the head pose held at the viseme's own pose of training.tsv;
//  - estimated pose (what `plavis track` does on a first frame): (α, t, r) from α = 0 at the
//    pose of the appearance model's reference image, the image tracked as a one-frame video.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/json.h"
#include "corpora/study/study_material.h"
#include "tracker/model/camera.h"
#include "tracker/track/track_video.h"

namespace plavis::study {

struct HeldOutViseme {
  std::string name;
  std::filesystem::path image;  ///< SESSION/tracking/<look>/images/…
  Eigen::VectorXd alpha;        ///< the inverted α (σ), the truth
  tracker::RigidMotion pose;    ///< world_from_skull of the inversion (r in radians)
  double rms_mm = 0;            ///< the inversion's RMS residual (the modelling error)
};

/// The test rows of MODEL/appearance/<look>/training.tsv (their α in the shape model's
/// parameter order), with their images from SESSION/tracking/<look>/visemes.tsv. Throws
/// core::InputError naming the file and line of a missing column, viseme or image, or when
/// fewer than 2 visemes are held out.
std::vector<HeldOutViseme> ReadHeldOutVisemes(const std::filesystem::path& session,
                                              const std::filesystem::path& model,
                                              const std::string& look,
                                              const std::vector<std::string>& parameters);

struct VisemeStudyRequest {
  StudyMaterial material;
  std::string look;
  std::vector<tracker::AppearanceKind> kinds;
  std::filesystem::path out;   ///< this look's folder (STUDY/visemes/<look>)
  std::filesystem::path root;  ///< the study folder (paths in the JSON are relative to it)
  int threads = 2;
  bool quiet = false;
  /// The optimisers each kind fits with (track_variant.h: named by the kind alone with the
  /// default {nelder-mead}, else "<kind>-<optimiser>").
  std::vector<tracker::Optimiser> optimisers = {tracker::Optimiser::kNelderMead};
  /// How the tracker searches (its starts, pre-fit, coarse-to-fine and restarts): `plavis
  /// track`'s defaults unless the study is told otherwise.
  tracker::SearchOptions search = {};
};

/// Fits every held-out viseme with every kind (and optimiser) under both protocols and writes,
/// under request.out: truth.tsv (the held-out visemes as a trajectory, row k at k / 50 s, cost =
/// rms_mm), known_pose/<kind>.tsv and estimated_pose/<kind>.tsv (the fits, same rows), and
/// known_pose/eval/, estimated_pose/eval/ (evaluation.{json,html} of tracker/eval). Returns the
/// look's summary (docs/TRACKING-STUDY.md, study.json "visemes").
core::Json StudyHeldOutVisemes(const VisemeStudyRequest& request);

/// The summary of one protocol from its evaluation.json: per kind the per-viseme 3D RMS
/// (`values`, in the visemes' order), their median/p90/max/mean, the share of visemes below the
/// mean modelling error, the three worst visemes, lip and parameter RMS errors, evaluations.
core::Json SummariseVisemeEvaluation(const core::Json& evaluation,
                                     const std::vector<std::string>& visemes,
                                     const std::vector<std::string>& kinds);

}  // namespace plavis::study
