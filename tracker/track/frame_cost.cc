#include "tracker/track/frame_cost.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Checks that an appearance model was built for this shape model's parameters.
void CheckParameters(const std::vector<std::string>& model_parameters, const ShapeModel& shape,
                     const char* what) {
  if (model_parameters != shape.parameter_names()) {
    throw core::InputError(std::string(what) +
                           " model: its parameters are not the shape model's (built for "
                           "another model folder?)");
  }
}

}  // namespace

RigidMotion ParameterLayout::Pose(const double* p, const RigidMotion& fixed) const {
  if (!with_pose) return fixed;
  RigidMotion pose;
  pose.t = Eigen::Vector3d(p[alpha_count], p[alpha_count + 1], p[alpha_count + 2]);
  pose.r = Eigen::Vector3d(p[alpha_count + 3], p[alpha_count + 4], p[alpha_count + 5]);
  return pose;
}

Eigen::VectorXd ParameterLayout::Pack(const Eigen::VectorXd& alpha, const RigidMotion& pose) const {
  Eigen::VectorXd p(size());
  p.head(alpha_count) = alpha;
  if (with_pose) {
    p.segment<3>(alpha_count) = pose.t;
    p.segment<3>(alpha_count + 3) = pose.r;
  }
  return p;
}

bool ProjectPoints(const Matrix34& P, const RigidMotion& pose, const Eigen::Matrix3Xd& points,
                   float* uv) {
  // Skull frame → pixels in one 3 × 4 matrix, signed so that depth > 0 in front (eq. 1.5).
  const Eigen::Matrix3d m = P.leftCols<3>();
  const double sign = m.determinant() > 0 ? 1.0 : -1.0;
  const Eigen::Matrix3d q = sign * m * pose.Rotation();
  const Eigen::Vector3d q4 = sign * (m * pose.t + P.col(3));
  bool in_front = true;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d h = q * points.col(i) + q4;
    if (!(h.z() > 0)) {
      uv[2 * i] = uv[2 * i + 1] = std::numeric_limits<float>::quiet_NaN();
      in_front = false;
      continue;
    }
    uv[2 * i] = static_cast<float>(h.x() / h.z());
    uv[2 * i + 1] = static_cast<float>(h.y() / h.z());
  }
  return in_front;
}

LocalAppearanceCost::LocalAppearanceCost(const ShapeModel& shape, const LocalAppearanceModel& model,
                                         const Matrix34& P, ParameterLayout layout,
                                         PenaltyOptions penalty)
    : model_(&model), P_(P), layout_(layout), penalty_(penalty) {
  CheckParameters(model.parameters, shape, "local appearance");
  penalty_.Check();
  const int l = static_cast<int>(model.points.size());
  const int k = static_cast<int>(shape.parameter_names().size());
  if (l == 0) throw core::InputError("local appearance model: no selected point");
  if (layout_.alpha_count != k)
    throw core::InputError("tracker: the parameter layout does not match the shape model");
  mean_.resize(3 * l);
  modes_.resize(3 * l, k);
  for (int i = 0; i < l; ++i) {
    const int point = model.points[i];
    if (point < 0 || point >= shape.point_count())
      throw core::InputError("local appearance model: point index out of the shape model");
    mean_.segment<3>(3 * i) = shape.mean().segment<3>(3 * point);
    modes_.middleRows<3>(3 * i) = shape.modes().middleRows<3>(3 * point);
  }
  alpha_.resize(k);
  points_.resize(3, l);
  uv_.resize(2 * l);
  observed_.resize(kDescriptorSize * l);
  predicted_.resize(kDescriptorSize * l);
}

double LocalAppearanceCost::operator()(const double* p) {
  if (planes_ == nullptr) throw core::Error("LocalAppearanceCost: no frame set");
  alpha_ = Eigen::Map<const Eigen::VectorXd>(p, layout_.alpha_count);
  // X_LA(α) = X0 + M_X α on the selected points only (eq. 1.11 restricted; eq. 3.6).
  Eigen::Map<Eigen::VectorXd>(points_.data(), points_.size()).noalias() = mean_ + modes_ * alpha_;
  if (!ProjectPoints(P_, layout_.Pose(p, fixed_pose_), points_, uv_.data())) return kInfinity;
  // LA_a(p) = A(I_a; S(p)) (eq. 3.7), LA_s = LA0 + M_LA α (eq. 3.5).
  clamped_ =
      SampleDescriptors(*planes_, uv_.data(), static_cast<int>(points_.cols()), observed_.data());
  model_->Predict(alpha_, predicted_.data());
  double squared = 0;
  for (std::size_t i = 0; i < observed_.size(); ++i) {
    const double e = static_cast<double>(observed_[i]) - predicted_[i];  // eq. 3.8
    squared += e * e;
  }
  return TrackingCost(squared, static_cast<std::int64_t>(observed_.size()), alpha_.data(),
                      layout_.alpha_count, penalty_) *
         prior_.Factor(layout_.Pose(p, fixed_pose_));
}

TextureCost::TextureCost(const ShapeModel& shape, const TextureModel& model, const Matrix34& P,
                         ParameterLayout layout, TextureSampling sampling, PenaltyOptions penalty,
                         TextureNormalisation normalisation)
    : shape_(&shape),
      P_(P),
      layout_(layout),
      penalty_(penalty),
      sampler_(model.space, sampling),
      residual_(model, sampling, normalisation) {
  CheckParameters(model.parameters, shape, "texture");
  penalty_.Check();
  const int k = static_cast<int>(shape.parameter_names().size());
  if (layout_.alpha_count != k)
    throw core::InputError("tracker: the parameter layout does not match the shape model");
  if (model.space.point_count != shape.point_count())
    throw core::InputError("texture model: its texture space is not over the shape model's points");
  alpha_.resize(k);
  points_.resize(3, shape.point_count());
}

void TextureCost::SetFrame(const cv::Mat* bgr) {
  residual_.SetImage(*bgr);
  image_ = bgr;
}

double TextureCost::operator()(const double* p) {
  if (image_ == nullptr) throw core::Error("TextureCost: no frame set");
  alpha_ = Eigen::Map<const Eigen::VectorXd>(p, layout_.alpha_count);
  Eigen::Map<Eigen::VectorXd>(points_.data(), points_.size()).noalias() =
      shape_->mean() + shape_->modes() * alpha_;
  // S(p): every texel of the posed, projected posture (eq. 3.2-3.3); then the analysed image
  // read there, T(α) (eq. 3.1) and e = I_a(S(p)) − I_s(p) on the intensity-normalised colours
  // (eq. 3.4), summed over the texels of the support that the model holds.
  sampler_.ProjectTexels(points_, P_, layout_.Pose(p, fixed_pose_));
  const TextureResidual::Sum sum = residual_.Accumulate(sampler_, alpha_.data());
  residual_size_ = 3 * sum.texels;
  return TrackingCost(sum.squared, residual_size_, alpha_.data(), layout_.alpha_count, penalty_) *
         prior_.Factor(layout_.Pose(p, fixed_pose_));
}

}  // namespace plavis::tracker
