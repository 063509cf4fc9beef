#include "corpora/study/image_fitter.h"

#include <Eigen/Core>

#include "core/error.h"
#include "tracker/track/local_least_squares.h"

namespace plavis::study {

KnownPoseFitter::KnownPoseFitter(const tracker::ShapeModel& shape,
                                 const std::filesystem::path& model_dir, const std::string& look,
                                 tracker::AppearanceKind kind, const tracker::Matrix34& P,
                                 const ImageFitOptions& options)
    : alpha_count_(static_cast<int>(shape.parameter_names().size())) {
  options.penalty.Check();
  if (!tracker::OptimiserApplies(options.method, kind)) {
    throw core::InputError(std::string("--optimiser ") + tracker::OptimiserName(options.method) +
                           ": not for " + tracker::AppearanceKindName(kind));
  }
  const tracker::ParameterLayout layout{alpha_count_, /*with_pose=*/false};
  tracker::NelderMeadOptions nm = options.optimiser;
  nm.initial_steps = options.steps.Steps(alpha_count_, /*with_pose=*/false);
  solver_ = std::make_unique<tracker::NelderMead>(alpha_count_, nm);
  const std::filesystem::path dir = tracker::AppearanceModelDir(model_dir, look, kind);
  if (tracker::IsTextureKind(kind)) {
    texture_model_ = tracker::LoadTextureModel(dir, shape);
    texture_ = std::make_unique<tracker::TextureCost>(shape, *texture_model_, P, layout,
                                                      texture_model_->sampling, options.penalty,
                                                      options.normalisation);
  } else {
    local_model_ = tracker::LoadLocalAppearanceModel(dir, shape);
    local_ = std::make_unique<tracker::LocalAppearanceCost>(shape, *local_model_, P, layout,
                                                            options.penalty);
    filter_ = std::make_unique<tracker::LocalFilter>(local_model_->filter);
    if (options.method == tracker::Optimiser::kLevenbergMarquardt) {
      tracker::MinpackLmOptions lm = options.levenberg_marquardt;
      lm.max_evaluations = options.optimiser.max_evaluations;  // one budget N for both
      lm.difference_steps = options.difference_steps.Steps(alpha_count_, /*with_pose=*/false);
      lm_ = std::make_unique<tracker::MinpackLm>(alpha_count_, local_->residual_count(), lm);
    }
  }
}

KnownPoseFitter::~KnownPoseFitter() = default;

tracker::NelderMeadResult KnownPoseFitter::Fit(const cv::Mat& bgr,
                                               const tracker::RigidMotion& pose) {
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(alpha_count_);
  if (texture_) {
    texture_->SetFrame(&bgr);
    texture_->SetFixedPose(pose);
    return solver_->Minimize(*texture_, start);
  }
  filter_->FilterFrame(bgr, cv::Rect(0, 0, bgr.cols, bgr.rows), &planes_);
  local_->SetFrame(&planes_);
  local_->SetFixedPose(pose);
  if (lm_) return tracker::FitLocalLeastSquares(*lm_, *local_, start);
  return solver_->Minimize(*local_, start);
}

}  // namespace plavis::study
