#pragma once
// One image fitted alone with the head pose known (thesis 4.2.1: "Les mouvements de tête ont été
// précisément déterminés durant la construction du modèle de forme; l'estimation n'a porté que
// sur les seuls paramètres articulatoires; la posture neutre est utilisée comme posture de
// départ de l'algorithme"): α minimising ε (eq. 3.9) of one appearance model by Nelder-Mead
// (section 3.4.1) or Levenberg-Marquardt (the optimiser study), from α = 0, the pose held. The
// cost, the penalty and the optimiser are tracker/track's, with the options `plavis track` uses by
// default.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "tracker/appearance/appearance_model.h"
#include "tracker/appearance/gaussian_filters.h"
#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"
#include "tracker/track/frame_cost.h"
#include "tracker/track/minpack_lm.h"
#include "tracker/track/nelder_mead.h"
#include "tracker/track/penalty.h"
#include "tracker/track/track_video.h"

namespace plavis::study {

struct ImageFitOptions {
  /// Nelder-Mead (the thesis's) or Levenberg-Marquardt (local appearance models only), with
  /// `plavis track`'s defaults: the same budget N (optimiser.max_evaluations) for both.
  tracker::Optimiser method = tracker::Optimiser::kNelderMead;
  tracker::MinpackLmOptions levenberg_marquardt;
  tracker::TrackingDifferenceSteps difference_steps;
  tracker::NelderMeadOptions optimiser;  ///< the thesis's stopping rules (δa, δr, δd, N)
  tracker::TrackingSimplexSteps steps;   ///< the initial simplex (0.5 σ per α)
  tracker::PenaltyOptions penalty;       ///< λ = 1/5, γ = 3 (eq. 3.10)
  /// Texture models: `plavis track`'s intensity normalisation (one mean over the face).
  tracker::TextureNormalisation normalisation = tracker::TextureNormalisation::kFace;
};

/// Not thread-safe (one per thread): it holds the solver, the cost's buffers and the filtered
/// planes of the last image.
class KnownPoseFitter {
 public:
  /// Loads MODEL/appearance/<look>/<kind> for `shape`; `P` is the analysed camera (world →
  /// pixels). Throws core::InputError naming the folder when the model is missing, or
  /// naming --optimiser when Levenberg-Marquardt is asked for a texture model.
  KnownPoseFitter(const tracker::ShapeModel& shape, const std::filesystem::path& model_dir,
                  const std::string& look, tracker::AppearanceKind kind, const tracker::Matrix34& P,
                  const ImageFitOptions& options = {});
  ~KnownPoseFitter();
  // The costs point at the loaded models: neither copied nor moved.
  KnownPoseFitter(const KnownPoseFitter&) = delete;
  KnownPoseFitter& operator=(const KnownPoseFitter&) = delete;

  /// α of `bgr` (CV_8UC3, OpenCV's BGR order) with the head at `pose`, from α = 0. The local
  /// descriptors are filtered over the whole image (LocalFilter gives, inside the region, the
  /// responses of the whole image: no region to choose for a single image).
  tracker::NelderMeadResult Fit(const cv::Mat& bgr, const tracker::RigidMotion& pose);

 private:
  int alpha_count_;
  std::unique_ptr<tracker::NelderMead> solver_;
  std::optional<tracker::TextureModel> texture_model_;
  std::optional<tracker::LocalAppearanceModel> local_model_;
  std::unique_ptr<tracker::TextureCost> texture_;
  std::unique_ptr<tracker::LocalAppearanceCost> local_;
  std::unique_ptr<tracker::MinpackLm> lm_;  // for Optimiser::kLevenbergMarquardt
  std::unique_ptr<tracker::LocalFilter> filter_;
  tracker::DescriptorPlanes planes_;
};

}  // namespace plavis::study
