#pragma once
// The tracker's cost function ε(p) for one analysed frame (thesis section 3.2):
// the analysis-by-synthesis difference e between the analysed image and what the face model
// predicts for the control vector p = (α, t, r) (eq. 1.12), normalised by its size, plus the
// penalty K(α) (eq. 3.9-3.10).
//  - LocalAppearanceCost (la_lin, la_cst): the descriptors of the analysed image at the
//    projections of the l selected points minus the model's descriptors (eq. 3.5-3.8); the
//    image is filtered once per frame over the face's bounding box (SetFrame), every
//    evaluation only projects l points and samples 8 planes there.
//  - TextureCost (tex_lin, tex_cst): the analysed image warped into texture space under the
//    projected posture (the support S(p) of eq. 3.3) minus the model's texture T(α) (eq.
//    3.1-3.4), both intensity-normalised (the thesis: non-black texels RGB / L, L = (R + G +
//    B) / 3; or by one L over the face: TextureNormalisation);
//    the sum over the texels is TextureResidual's (texture_residual.h), by blocks in cache.
// Both allocate nothing per evaluation: every buffer is sized by the constructor.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "tracker/appearance/appearance_model.h"
#include "tracker/appearance/gaussian_filters.h"
#include "tracker/appearance/texture_space.h"
#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"
#include "tracker/track/penalty.h"
#include "tracker/track/pose_prior.h"
#include "tracker/track/texture_residual.h"

namespace plavis::tracker {

/// How the optimiser's vector p maps onto (α, t, r): the α of the shape model first, then,
/// when the pose is estimated, tx ty tz (mm) and rx ry rz (radians). A fixed pose is held.
struct ParameterLayout {
  int alpha_count = 7;
  bool with_pose = true;
  int size() const { return alpha_count + (with_pose ? 6 : 0); }
  /// The pose of p (or `fixed` when the pose is not estimated).
  RigidMotion Pose(const double* p, const RigidMotion& fixed) const;
  /// p from α and a pose (size()).
  Eigen::VectorXd Pack(const Eigen::VectorXd& alpha, const RigidMotion& pose) const;
};

/// The projection of skull-frame points moved by a pose: u, v per point into `uv` (2 per
/// point). Returns false when a point is at or behind the camera (its uv is then NaN).
bool ProjectPoints(const Matrix34& P, const RigidMotion& pose, const Eigen::Matrix3Xd& points,
                   float* uv);

/// ε(p) with the local appearance models (eq. 3.5-3.9).
class LocalAppearanceCost {
 public:
  /// `P` is the analysed camera (world → pixels). The model's points must be the shape's.
  LocalAppearanceCost(const ShapeModel& shape, const LocalAppearanceModel& model, const Matrix34& P,
                      ParameterLayout layout, PenaltyOptions penalty = {});

  /// The filtered planes of the frame to analyse (kept by pointer: they must outlive the
  /// evaluations of that frame).
  void SetFrame(const DescriptorPlanes* planes) { planes_ = planes; }
  /// The head pose held when the layout does not estimate it.
  void SetFixedPose(const RigidMotion& pose) { fixed_pose_ = pose; }
  /// ε(p) multiplied by the pose prior's 1 + μ q against `reference` from now on (pose_prior.h;
  /// only when the layout estimates the pose and options.enabled()); ClearPosePrior ends it.
  void SetPosePrior(const PosePriorOptions& options, const RigidMotion& reference) {
    prior_.Set(options, reference, layout_.with_pose);
  }
  void ClearPosePrior() { prior_.Clear(); }

  /// ε(p). +∞ when a selected point falls behind the camera.
  double operator()(const double* p);

  /// N_e = 8 l (constant: eq. 3.8).
  int residual_size() const { return static_cast<int>(observed_.size()); }

  /// ε(p) as a least-squares residual, for Levenberg-Marquardt (levenberg_marquardt.h):
  /// residual_count() = N_e + k values (k = the α count), r_i = e_i / N_e for i < N_e
  /// (eq. 3.8), then r_{N_e+j} = sqrt(ρ(α_j) (2 D + K)) (eq. 3.10), with D = ‖e‖₂ / N_e and
  /// K = K(α) = Σ ρ(α_j); so ‖r‖² = D² + K (2 D + K) = (D + K)² = ε(p)² exactly, and minimising
  /// ½‖r‖² is minimising ε (ε ≥ 0). Every entry +∞ where ε is +∞ (frame_residuals.cc).
  void Residuals(const double* p, double* r);
  int residual_count() const { return residual_size() + layout_.alpha_count; }
  /// Points sampled outside the filtered planes (clamped) at the last evaluation.
  int clamped() const { return clamped_; }

 private:
  const LocalAppearanceModel* model_;
  Matrix34 P_;
  ParameterLayout layout_;
  PenaltyOptions penalty_;
  RigidMotion fixed_pose_;
  ActivePosePrior prior_;
  const DescriptorPlanes* planes_ = nullptr;
  Eigen::VectorXd mean_;   // X0 of the selected points (3 l)
  Eigen::MatrixXd modes_;  // M_X of the selected points (3 l × parameters)
  Eigen::VectorXd alpha_;
  Eigen::Matrix3Xd points_;
  std::vector<float> uv_, observed_, predicted_;
  int clamped_ = 0;
};

/// ε(p) with the texture models (eq. 3.1-3.4, 3.9).
class TextureCost {
 public:
  /// `normalisation`: the thesis's per texel by default (texture_residual.h).
  TextureCost(const ShapeModel& shape, const TextureModel& model, const Matrix34& P,
              ParameterLayout layout, TextureSampling sampling, PenaltyOptions penalty = {},
              TextureNormalisation normalisation = TextureNormalisation::kTexel);

  /// The analysed frame (CV_8UC3, OpenCV's BGR order), kept by pointer (it must outlive the
  /// evaluations of that frame) and copied once (TextureResidual::SetImage). Throws
  /// InputError for another type.
  void SetFrame(const cv::Mat* bgr);
  void SetFixedPose(const RigidMotion& pose) { fixed_pose_ = pose; }
  /// As LocalAppearanceCost::SetPosePrior.
  void SetPosePrior(const PosePriorOptions& options, const RigidMotion& reference) {
    prior_.Set(options, reference, layout_.with_pose);
  }
  void ClearPosePrior() { prior_.Clear(); }

  /// ε(p); +∞ when no modelled texel is visible.
  double operator()(const double* p);

  /// N_e of the last evaluation: 3 × the texels in the support that the model holds.
  std::int64_t residual_size() const { return residual_size_; }

 private:
  const ShapeModel* shape_;
  Matrix34 P_;
  ParameterLayout layout_;
  PenaltyOptions penalty_;
  RigidMotion fixed_pose_;
  ActivePosePrior prior_;
  const cv::Mat* image_ = nullptr;
  TextureSampler sampler_;
  TextureResidual residual_;
  Eigen::VectorXd alpha_;
  Eigen::Matrix3Xd points_;
  std::int64_t residual_size_ = 0;
};

}  // namespace plavis::tracker
