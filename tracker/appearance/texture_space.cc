#include "tracker/appearance/texture_space.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

namespace {

/// The front-most front-facing triangle at every grid centre (orthographic along z).
struct Raster {
  std::vector<int> triangle;  // per grid cell, -1 = none
  std::vector<float> depth;
  std::vector<std::array<double, 3>> weights;
};

void RasteriseTriangle(const TextureSpace& s, const std::array<Eigen::Vector3d, 3>& v, int t,
                       Raster* raster) {
  const double x_lo = std::min({v[0].x(), v[1].x(), v[2].x()});
  const double x_hi = std::max({v[0].x(), v[1].x(), v[2].x()});
  const double y_lo = std::min({v[0].y(), v[1].y(), v[2].y()});
  const double y_hi = std::max({v[0].y(), v[1].y(), v[2].y()});
  const int c0 = std::max(0, static_cast<int>(std::ceil((x_lo - s.x0) / s.texel_mm)));
  const int c1 = std::min(s.width - 1, static_cast<int>(std::floor((x_hi - s.x0) / s.texel_mm)));
  const int r0 = std::max(0, static_cast<int>(std::ceil((s.y0 - y_hi) / s.texel_mm)));
  const int r1 = std::min(s.height - 1, static_cast<int>(std::floor((s.y0 - y_lo) / s.texel_mm)));
  // Barycentric weights from the signed areas (edge functions) in the x-y plane.
  const auto area = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       const Eigen::Vector2d& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  };
  const Eigen::Vector2d a = v[0].head<2>(), b = v[1].head<2>(), c = v[2].head<2>();
  const double total = area(a, b, c);  // > 0: front-facing (checked by the caller)
  for (int r = r0; r <= r1; ++r) {
    for (int col = c0; col <= c1; ++col) {
      const Eigen::Vector2d p(s.x0 + col * s.texel_mm, s.y0 - r * s.texel_mm);
      const std::array<double, 3> w = {area(p, b, c) / total, area(a, p, c) / total,
                                       area(a, b, p) / total};
      if (w[0] < 0 || w[1] < 0 || w[2] < 0) continue;
      const double z = w[0] * v[0].z() + w[1] * v[1].z() + w[2] * v[2].z();
      const std::size_t cell = static_cast<std::size_t>(r) * s.width + col;
      if (raster->triangle[cell] >= 0 && raster->depth[cell] >= z) continue;
      raster->triangle[cell] = t;
      raster->depth[cell] = static_cast<float>(z);
      raster->weights[cell] = w;
    }
  }
}

/// (u, v) and h_z of `count` texels of one triangle whose vertices project to the homogeneous
/// a, b, c: h = w0 a + w1 b + w2 c. Kept apart so that the compiler vectorises it, for AVX-512,
/// AVX2 or the baseline, whichever the processor has (function multi-versioning; the same
/// values in the three: element-wise IEEE operations, no fused multiply-add: this file is
/// compiled with -ffp-contract=off).
__attribute__((target_clones("avx512f", "avx2", "default"))) void ProjectTriangleTexels(
    const float* __restrict w0, const float* __restrict w1, const float* __restrict w2, int count,
    const float* a, const float* b, const float* c, float* __restrict u, float* __restrict v,
    float* __restrict z) {
  const float ax = a[0], ay = a[1], az = a[2], bx = b[0], by = b[1], bz = b[2], cx = c[0],
              cy = c[1], cz = c[2];
  for (int x = 0; x < count; ++x) {
    const float hx = w0[x] * ax + w1[x] * bx + w2[x] * cx;
    const float hy = w0[x] * ay + w1[x] * by + w2[x] * cy;
    const float hz = w0[x] * az + w1[x] * bz + w2[x] * cz;
    const float inverse = 1.f / hz;
    u[x] = hx * inverse;
    v[x] = hy * inverse;
    z[x] = hz;
  }
}

}  // namespace

void TextureSpaceOptions::Check() const {
  if (!(texel_mm >= 0.05 && texel_mm <= 20)) {
    throw core::InputError(
        core::Format("texture space: texel_mm = %g, expected in [0.05, 20] mm", texel_mm));
  }
}

TextureSpace BuildTextureSpace(const ShapeModel& model, const FaceMesh& mesh,
                               const TextureSpaceOptions& options) {
  options.Check();
  const Eigen::Matrix3Xd x0 = model.SynthesizePoints(Eigen::VectorXd::Zero(
      static_cast<Eigen::Index>(model.parameter_names().size())));  // the neutral posture
  // The front-facing triangles of the reference shape.
  std::vector<int> front;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (const int i : mesh.triangles[t]) {
      if (i < 0 || i >= model.point_count()) {
        throw core::InputError(
            core::Format("texture space: mesh triangle %zu indexes point %d of "
                         "a model of %d points",
                         t, i, model.point_count()));
      }
    }
    const auto& [i, j, k] = mesh.triangles[t];
    const Eigen::Vector3d n = (x0.col(j) - x0.col(i)).cross(x0.col(k) - x0.col(i));
    if (n.z() > 0) front.push_back(static_cast<int>(t));
  }
  if (front.empty()) throw core::InputError("texture space: the mesh has no front-facing triangle");

  TextureSpace s;
  s.texel_mm = options.texel_mm;
  s.point_count = model.point_count();
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const int t : front) {
    for (const int i : mesh.triangles[t]) {
      x_lo = std::min(x_lo, x0(0, i)), x_hi = std::max(x_hi, x0(0, i));
      y_lo = std::min(y_lo, x0(1, i)), y_hi = std::max(y_hi, x0(1, i));
    }
  }
  s.x0 = std::floor(x_lo / s.texel_mm) * s.texel_mm;
  s.y0 = std::ceil(y_hi / s.texel_mm) * s.texel_mm;
  s.width = static_cast<int>(std::floor((x_hi - s.x0) / s.texel_mm)) + 1;
  s.height = static_cast<int>(std::floor((s.y0 - y_lo) / s.texel_mm)) + 1;

  Raster raster;
  const std::size_t cells = static_cast<std::size_t>(s.width) * s.height;
  raster.triangle.assign(cells, -1);
  raster.depth.assign(cells, 0.f);
  raster.weights.resize(cells);
  for (const int t : front) {
    const auto& [i, j, k] = mesh.triangles[t];
    RasteriseTriangle(s, {x0.col(i), x0.col(j), x0.col(k)}, t, &raster);
  }

  // Texels grouped by triangle (in the mesh's order), row-major within a triangle.
  std::vector<std::size_t> order;
  for (std::size_t cell = 0; cell < cells; ++cell) {
    if (raster.triangle[cell] >= 0) order.push_back(cell);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return raster.triangle[a] < raster.triangle[b];
  });
  int previous = -1;
  for (const std::size_t cell : order) {
    const int t = raster.triangle[cell];
    if (t != previous) {
      s.triangle_begin.push_back(s.texel_count());
      s.triangles.push_back(mesh.triangles[t]);
      previous = t;
    }
    s.col.push_back(static_cast<std::int32_t>(cell % s.width));
    s.row.push_back(static_cast<std::int32_t>(cell / s.width));
    s.triangle.push_back(static_cast<std::int32_t>(s.triangles.size() - 1));
    for (const double w : raster.weights[cell]) s.weights.push_back(static_cast<float>(w));
  }
  s.triangle_begin.push_back(s.texel_count());
  return s;
}

const char* TextureSamplingName(TextureSampling sampling) {
  return sampling == TextureSampling::kNearest ? "nearest" : "bilinear";
}

TextureSampling ParseTextureSampling(const std::string& name, const std::string& what) {
  if (name == "nearest") return TextureSampling::kNearest;
  if (name == "bilinear") return TextureSampling::kBilinear;
  throw core::InputError(what + ": '" + name + "', expected nearest or bilinear");
}

TextureSampler::TextureSampler(const TextureSpace& space, TextureSampling sampling)
    : space_(&space),
      sampling_(sampling),
      projected_(3 * static_cast<std::size_t>(space.point_count)),
      facing_(space.triangles.size()),
      u_(space.texel_count()),
      v_(space.texel_count()),
      z_(space.texel_count()) {
  for (int t = 0; t < space.texel_count(); ++t) {
    w0_.push_back(space.weights[3 * t]);
    w1_.push_back(space.weights[3 * t + 1]);
    w2_.push_back(space.weights[3 * t + 2]);
  }
}

void TextureSampler::ProjectTexels(const Eigen::Matrix3Xd& points, const Matrix34& P,
                                   const RigidMotion& pose) {
  const TextureSpace& s = *space_;
  if (points.cols() != s.point_count) {
    throw core::InputError(
        core::Format("texture sampling: a posture of %ld points for a texture "
                     "space over %d",
                     static_cast<long>(points.cols()), s.point_count));
  }
  // Skull frame → pixels in one 3 × 4 matrix, signed so that depth > 0 in front (eq. 1.4-1.5).
  const Eigen::Matrix3d rotation = pose.Rotation();
  const Eigen::Matrix3d m = P.leftCols<3>();
  const double sign = m.determinant() > 0 ? 1.0 : -1.0;
  const Eigen::Matrix3d q = sign * m * rotation;
  const Eigen::Vector3d q4 = sign * (m * pose.t + P.col(3));
  // The camera centre in the skull frame, for the facing test of the triangles.
  const Eigen::Vector3d centre_world = -m.inverse() * P.col(3);
  const Eigen::Vector3d centre = rotation.transpose() * (centre_world - pose.t);
  for (int i = 0; i < s.point_count; ++i) {
    const Eigen::Vector3d h = q * points.col(i) + q4;
    projected_[3 * i] = static_cast<float>(h.x());
    projected_[3 * i + 1] = static_cast<float>(h.y());
    projected_[3 * i + 2] = static_cast<float>(h.z());
  }
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& [i, j, k] = s.triangles[t];
    const Eigen::Vector3d a = points.col(i);
    const Eigen::Vector3d n = (points.col(j) - a).cross(points.col(k) - a);
    facing_[t] = n.dot(centre - a) > 0;
  }

  // Pass 1 (vectorisable): each texel's projection, perspective-exact since P is linear in
  // homogeneous coordinates: h = Σ w_k h_k, (u, v) = (h_x, h_y) / h_z, kept with h_z (> 0 in
  // front of the camera; 0 on a triangle facing away).
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const int begin = s.triangle_begin[t], end = s.triangle_begin[t + 1];
    if (!facing_[t]) {
      std::fill(z_.begin() + begin, z_.begin() + end, 0.f);
      continue;
    }
    const float* ha = &projected_[3 * s.triangles[t][0]];
    const float* hb = &projected_[3 * s.triangles[t][1]];
    const float* hc = &projected_[3 * s.triangles[t][2]];
    ProjectTriangleTexels(w0_.data() + begin, w1_.data() + begin, w2_.data() + begin, end - begin,
                          ha, hb, hc, u_.data() + begin, v_.data() + begin, z_.data() + begin);
  }
}

int TextureSampler::SampleTexture(const cv::Mat& image, const Eigen::Matrix3Xd& points,
                                  const Matrix34& P, const RigidMotion& pose, float* out_rgb,
                                  std::uint8_t* out_mask) {
  const TextureSpace& s = *space_;
  if (image.empty() || image.type() != CV_8UC3) {
    throw core::InputError("texture sampling: expected an 8-bit 3-channel (BGR) image");
  }
  ProjectTexels(points, P, pose);

  // Pass 2: the support (the nearest pixel is in the image, whatever the sampling, so that
  // the support does not depend on it) and the image's values there.
  const int w = image.cols, h = image.rows;
  const float u_end = w - 0.5f, v_end = h - 0.5f;
  const std::size_t step = image.step;
  const std::uint8_t* pixels = image.data;
  const int texels = s.texel_count();
  int support = 0;
  if (sampling_ == TextureSampling::kNearest) {
    for (int x = 0; x < texels; ++x) {
      const float u = u_[x], v = v_[x];
      float* rgb = out_rgb + 3 * x;
      const bool inside = z_[x] > 0 && u >= -0.5f && u < u_end && v >= -0.5f && v < v_end;
      out_mask[x] = inside;
      if (!inside) {
        rgb[0] = rgb[1] = rgb[2] = 0.f;
        continue;
      }
      // u + 0.5 > 0 here: truncation is the floor.
      const std::uint8_t* p =
          pixels + static_cast<int>(v + 0.5f) * step + 3 * static_cast<int>(u + 0.5f);
      rgb[0] = p[2], rgb[1] = p[1], rgb[2] = p[0];
      ++support;
    }
    return support;
  }
  const float u_max = static_cast<float>(w - 1), v_max = static_cast<float>(h - 1);
  for (int x = 0; x < texels; ++x) {
    float u = u_[x], v = v_[x];
    float* rgb = out_rgb + 3 * x;
    const bool inside = z_[x] > 0 && u >= -0.5f && u < u_end && v >= -0.5f && v < v_end;
    out_mask[x] = inside;
    if (!inside) {
      rgb[0] = rgb[1] = rgb[2] = 0.f;
      continue;
    }
    // Within half a pixel of the border the border pixels are repeated.
    u = std::min(std::max(u, 0.f), u_max);
    v = std::min(std::max(v, 0.f), v_max);
    const int u0 = static_cast<int>(u), v0 = static_cast<int>(v);
    const int du = u0 + 1 < w ? 3 : 0;
    const std::size_t dv = v0 + 1 < h ? step : 0;
    const float au = u - u0, av = v - v0;
    const float w00 = (1 - au) * (1 - av), w01 = au * (1 - av), w10 = (1 - au) * av, w11 = au * av;
    const std::uint8_t* p = pixels + v0 * step + 3 * u0;
    for (int c = 0; c < 3; ++c)
      rgb[2 - c] = w00 * p[c] + w01 * p[du + c] + w10 * p[dv + c] + w11 * p[dv + du + c];
    ++support;
  }
  return support;
}

}  // namespace plavis::tracker
