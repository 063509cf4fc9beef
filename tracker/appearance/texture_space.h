#pragma once
// The texture space of the face (thesis section 2.2.1.1): images are normalised onto a
// reference 3D shape, the neutral posture X(0) = X0, by texture mapping. A texel is a pixel of
// a fixed frontal (orthographic, along the skull frame's z) rendering of the reference shape's
// face mesh (tracker/model/face_mesh.h), stored as the mesh triangle it lies on and its
// barycentric weights there, so that the same texel on any posture X(α) is the same
// combination of that triangle's vertices.
//
// Warping an image into texture space for a posture, a head pose and a camera (what the
// tracker does for every evaluation of its cost, thesis section 3.2.1) is done in C++ by
// TextureSampler::SampleTexture: per texel, its 3D point is projected and the image sampled
// there (nearest pixel as the thesis's OpenGL, or bilinear). Texels of triangles facing away
// from the camera, behind it, or projected outside the image are masked: the support S(p).

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tracker/model/camera.h"
#include "tracker/model/face_mesh.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

struct TextureSpaceOptions {
  /// Side of a texel on the reference shape's frontal view (mm). 1 mm gives 14 288 texels on
  /// the virtual speaker's face, sampled in about 53 µs per posture on one core
  /// (docs/APPEARANCE.md); the tracker's ε (projection, sampling, T(α), residual: tracker/
  /// track/texture_residual.h) at ~360 evaluations per frame runs at about 25 frames/s
  /// (docs/BENCHMARKS.md "Tracking").
  double texel_mm = 1.0;
  /// Throws core::InputError naming the option at fault and what is expected.
  void Check() const;
};

/// The texels: a frontal grid over the reference shape, texels sorted by triangle.
struct TextureSpace {
  double texel_mm = 1.0;
  /// Grid: texel (col, row) has its centre at skull-frame x = x0 + col · texel_mm,
  /// y = y0 − row · texel_mm (rows go down the face, like an image seen facing the speaker).
  int width = 0, height = 0;
  double x0 = 0, y0 = 0;
  std::vector<std::array<int, 3>> triangles;  ///< the face mesh (indices into model points)
  /// Texels of triangle t are [triangle_begin[t], triangle_begin[t + 1]).
  std::vector<std::int32_t> triangle_begin;
  std::vector<std::int32_t> col, row;  ///< per texel
  std::vector<std::int32_t> triangle;  ///< per texel
  std::vector<float> weights;          ///< per texel, 3 barycentric weights (sum 1)
  int texel_count() const { return static_cast<int>(col.size()); }
  int point_count = 0;  ///< of the shape model the triangles index
};

/// Rasterises the reference shape X0 of `model` orthographically along z with a depth test:
/// each grid centre inside a triangle whose normal faces +z (the front) becomes a texel of the
/// front-most such triangle. Throws InputError for bad options, an empty mesh or a mesh
/// indexing beyond the model's points.
TextureSpace BuildTextureSpace(const ShapeModel& model, const FaceMesh& mesh,
                               const TextureSpaceOptions& options = {});

/// How an image is read at a texel's projection (u, v), pixel centres at integers. Either way
/// the texel is in the support when its nearest pixel is in the image: −0.5 ≤ u < W − 0.5,
/// −0.5 ≤ v < H − 0.5.
enum class TextureSampling {
  kNearest,   ///< the nearest pixel (the thesis, section 2.2.1.1)
  kBilinear,  ///< the 2 × 2 nearest pixels, weighted (border pixels repeated half a pixel out)
};
/// "nearest" / "bilinear"; ParseTextureSampling throws InputError naming `what` otherwise.
const char* TextureSamplingName(TextureSampling sampling);
TextureSampling ParseTextureSampling(const std::string& name, const std::string& what);

/// Warps images into a texture space. Holds per-vertex and per-triangle scratch sized once,
/// so that SampleTexture allocates nothing; not thread-safe (one sampler per thread).
class TextureSampler {
 public:
  TextureSampler(const TextureSpace& space, TextureSampling sampling);

  /// Reads `image` (CV_8UC3, OpenCV's BGR order) at every texel of the posture `points` (3 ×
  /// point_count, skull frame, mm: X(α) of eq. 1.11) moved by `pose` (world_from_skull) and
  /// seen by the camera `P` (world → pixels, pixel centres at integers, eq. 1.5). Writes
  /// out_rgb[3 t .. 3 t + 2] = R, G, B (0 … 255) and out_mask[t] = 1 for each texel t of the
  /// support, out_mask[t] = 0 (and RGB 0) elsewhere. Returns the support's size. Throws
  /// InputError for an image that is not CV_8UC3 or a posture of the wrong size.
  int SampleTexture(const cv::Mat& image, const Eigen::Matrix3Xd& points, const Matrix34& P,
                    const RigidMotion& pose, float* out_rgb, std::uint8_t* out_mask);

  /// SampleTexture's first phase alone, for callers that read the image themselves (the
  /// tracker's texture cost, tracker/track/texture_residual.h): projects every texel of the
  /// posture `points` moved by `pose` and seen by `P`. Afterwards u()[t], v()[t] are texel
  /// t's image coordinates and z()[t] its homogeneous depth, > 0 in front of the camera and
  /// 0 on a triangle facing away; the support is z > 0, −0.5 ≤ u < W − 0.5, −0.5 ≤ v < H − 0.5.
  /// Throws InputError for a posture of the wrong size.
  void ProjectTexels(const Eigen::Matrix3Xd& points, const Matrix34& P, const RigidMotion& pose);
  const float* u() const { return u_.data(); }
  const float* v() const { return v_.data(); }
  const float* z() const { return z_.data(); }

  const TextureSpace& space() const { return *space_; }
  TextureSampling sampling() const { return sampling_; }

 private:
  const TextureSpace* space_;
  TextureSampling sampling_;
  std::vector<float> projected_;      // 3 per vertex: homogeneous image coordinates
  std::vector<std::uint8_t> facing_;  // per triangle
  std::vector<float> w0_, w1_, w2_;   // the texels' weights, one array each (vectorisable)
  std::vector<float> u_, v_, z_;      // per texel: where it projects, its depth's sign
};

}  // namespace plavis::tracker
