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
                      layout_.alpha_count, penalty_);
}

TextureCost::TextureCost(const ShapeModel& shape, const TextureModel& model, const Matrix34& P,
                         ParameterLayout layout, TextureSampling sampling, PenaltyOptions penalty)
    : shape_(&shape),
      model_(&model),
      P_(P),
      layout_(layout),
      penalty_(penalty),
      sampling_(sampling),
      sampler_(model.space, sampling) {
  CheckParameters(model.parameters, shape, "texture");
  penalty_.Check();
  const int k = static_cast<int>(shape.parameter_names().size());
  if (layout_.alpha_count != k)
    throw core::InputError("tracker: the parameter layout does not match the shape model");
  if (model.space.point_count != shape.point_count())
    throw core::InputError("texture model: its texture space is not over the shape model's points");
  alpha_.resize(k);
  points_.resize(3, shape.point_count());
  PackModelRows();
}

void TextureCost::PackModelRows() {
  // Only the modelled texels, in texel order, with their T0 and M_T columns packed alike, and
  // where each block of kBlock texel indices starts among them: the cost reads one compact
  // array per column, a block at a time (in cache), instead of T(α) over every texel.
  const TextureModel& model = *model_;
  const int m = model.space.texel_count();
  const int modes = static_cast<int>(model.mt.cols());
  texels_.clear();
  for (int t = 0; t < m; ++t)
    if (model.valid[t]) texels_.push_back(t);
  const Eigen::Index n = static_cast<Eigen::Index>(texels_.size());
  t0_.resize(3 * n);
  mt_.resize(3 * n, modes);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index r = 3 * static_cast<Eigen::Index>(texels_[j]) + c;
      t0_(3 * j + c) = model.t0(r);
      for (int k = 0; k < modes; ++k) mt_(3 * j + c, k) = model.mt(r, k);
    }
  }
  block_begin_.assign((m + kBlock - 1) / kBlock + 1, 0);
  std::size_t j = 0;
  for (std::size_t b = 0; b + 1 < block_begin_.size(); ++b) {
    block_begin_[b] = static_cast<std::int32_t>(j);
    while (j < texels_.size() && texels_[j] < static_cast<std::int32_t>((b + 1) * kBlock)) ++j;
  }
  block_begin_.back() = static_cast<std::int32_t>(j);
  sampled_.resize(3 * kBlock);
  predicted_.resize(3 * kBlock);
  weight_.resize(kBlock);
}

double TextureCost::operator()(const double* p) {
  if (image_ == nullptr) throw core::Error("TextureCost: no frame set");
  if (image_->empty() || image_->type() != CV_8UC3)
    throw core::InputError("texture cost: expected an 8-bit 3-channel (BGR) image");
  alpha_ = Eigen::Map<const Eigen::VectorXd>(p, layout_.alpha_count);
  Eigen::Map<Eigen::VectorXd>(points_.data(), points_.size()).noalias() =
      shape_->mean() + shape_->modes() * alpha_;
  // The support S(p): each texel's projection under the posed posture (eq. 3.2-3.3).
  sampler_.ProjectTexels(points_, P_, layout_.Pose(p, fixed_pose_));
  const std::int32_t texels = sampling_ == TextureSampling::kNearest
                                  ? Accumulate<TextureSampling::kNearest>()
                                  : Accumulate<TextureSampling::kBilinear>();
  const std::int64_t count = 3 * static_cast<std::int64_t>(texels);
  residual_size_ = count;
  return TrackingCost(squared_, count, alpha_.data(), layout_.alpha_count, penalty_);
}

template <TextureSampling kSampling>
std::int32_t TextureCost::Accumulate() {
  // Block by block of kBlock texel indices, over the modelled texels only, the same arithmetic
  // in the same order as TextureSampler::SampleTexture, then TextureModel::Predict, then the
  // residual over every texel (a texel outside the support weighs 0 and adds +0 exactly):
  //   I_a(S(p)): the image at the texel's projection (nearest pixel or bilinear; eq. 3.3);
  //   T(α) = T0 + M_T α (eq. 3.1);
  //   e = I_a / L_a − T / L_s per channel, L = (R + G + B) / 3 (non-black; eq. 3.4).
  // Squares are summed in float within a block and the blocks in double.
  const cv::Mat& image = *image_;
  const int w = image.cols, h = image.rows;
  const float u_end = w - 0.5f, v_end = h - 0.5f;
  const float u_max = static_cast<float>(w - 1), v_max = static_cast<float>(h - 1);
  const std::size_t step = image.step;
  const std::uint8_t* pixels = image.data;
  const float* u_of = sampler_.u();
  const float* v_of = sampler_.v();
  const float* z_of = sampler_.z();
  float* a = sampled_.data();
  float* s = predicted_.data();
  float* weight = weight_.data();
  double squared = 0;
  std::int32_t texels = 0;
  for (std::size_t b = 0; b + 1 < block_begin_.size(); ++b) {
    const std::int32_t lo = block_begin_[b], n = block_begin_[b + 1] - lo;
    if (n == 0) continue;
    // 1. The image at the block's texels (0 outside the support).
    for (std::int32_t i = 0; i < n; ++i) {
      const std::int32_t t = texels_[lo + i];
      float u = u_of[t], v = v_of[t];
      float* rgb = a + 3 * i;
      const bool inside = z_of[t] > 0 && u >= -0.5f && u < u_end && v >= -0.5f && v < v_end;
      weight[i] = static_cast<float>(inside);
      if (!inside) {
        rgb[0] = rgb[1] = rgb[2] = 0.f;
        continue;
      }
      if constexpr (kSampling == TextureSampling::kNearest) {
        const std::uint8_t* px =
            pixels + static_cast<int>(v + 0.5f) * step + 3 * static_cast<int>(u + 0.5f);
        rgb[0] = px[2], rgb[1] = px[1], rgb[2] = px[0];
      } else {
        u = std::min(std::max(u, 0.f), u_max);
        v = std::min(std::max(v, 0.f), v_max);
        const int u0 = static_cast<int>(u), v0 = static_cast<int>(v);
        const int du = u0 + 1 < w ? 3 : 0;
        const std::size_t dv = v0 + 1 < h ? step : 0;
        const float au = u - u0, av = v - v0;
        const float w00 = (1 - au) * (1 - av), w01 = au * (1 - av), w10 = (1 - au) * av,
                    w11 = au * av;
        const std::uint8_t* px = pixels + v0 * step + 3 * u0;
        for (int c = 0; c < 3; ++c)
          rgb[2 - c] = w00 * px[c] + w01 * px[du + c] + w10 * px[dv + c] + w11 * px[dv + du + c];
      }
    }
    // 2. T(α) there (vectorised over the block).
    Eigen::Map<Eigen::VectorXf> predicted(s, 3 * n);
    predicted = t0_.segment(3 * lo, 3 * n);
    for (Eigen::Index k = 0; k < mt_.cols(); ++k)
      predicted += static_cast<float>(alpha_(k)) * mt_.col(k).segment(3 * lo, 3 * n);
    // 3. The residual.
    float squared_f = 0;
    for (std::int32_t i = 0; i < n; ++i) {
      const float la = a[3 * i] + a[3 * i + 1] + a[3 * i + 2];
      const float ls = s[3 * i] + s[3 * i + 1] + s[3 * i + 2];
      const float ka = la > 0 ? 3.0f / la : 0.0f;
      const float ks = ls > 0 ? 3.0f / ls : 0.0f;
      const float e0 = a[3 * i] * ka - s[3 * i] * ks;
      const float e1 = a[3 * i + 1] * ka - s[3 * i + 1] * ks;
      const float e2 = a[3 * i + 2] * ka - s[3 * i + 2] * ks;
      squared_f += weight[i] * (e0 * e0 + e1 * e1 + e2 * e2);
      texels += static_cast<std::int32_t>(weight[i]);
    }
    squared += squared_f;
  }
  squared_ = squared;
  return texels;
}

}  // namespace plavis::tracker
