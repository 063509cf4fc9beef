#pragma once
// The face renderers of the stimuli (thesis chapter 5): the point-light face of section 5.2.3, a
// Gouraud-shaded grey surface (the look of the nomograms, fig. 1.8) and a textured, studio-lit
// surface with optional glued beads (the "natural" video). All render offscreen through stimuli/gl,
// deterministically (same input → same pixels, on either backend).
//
// Frames: the skull frame of the thesis (mm, origin at the upper incisors, x to the speaker's
// left, y up, z out of the face). The camera looks at the face from +z; the image is as seen by
// a viewer facing the speaker, so the speaker's left (+x) is on the image's right.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/image.h"
#include "stimuli/gl/gl_context.h"
#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"

namespace plavis::stimuli {

/// A triangle mesh to render. Positions in mm in the skull frame.
struct RenderMesh {
  Eigen::Matrix3Xf vertices;
  /// Outward unit normals per vertex; empty → computed per vertex from the triangles
  /// (area-weighted face normals; triangles counter-clockwise seen from outside).
  Eigen::Matrix3Xf normals;
  std::vector<std::array<int, 3>> triangles;
  /// Per-vertex RGB in 0 … 1 (optional; empty → white, i.e. the texture alone).
  Eigen::Matrix3Xf colours;
  /// Per-vertex texture coordinates, (0, 0) = the texture's top-left pixel (optional).
  Eigen::Matrix2Xf uv;
  /// Multiplied with the vertex colour when uv is given (optional; not owned).
  const core::Image* texture = nullptr;
  /// A closed surface whose triangles are all counter-clockwise seen from outside: the
  /// textured renderer then culls back faces (the same image, half the shading work).
  bool closed = false;
};

/// The presentation camera (thesis 5.4.1.2: window 384 × 576 px, face turned −10° about y).
struct View {
  int width = 384, height = 576;
  /// The head's rotation about the vertical axis through `centre` (degrees). Negative turns the
  /// nose towards the speaker's right, i.e. the image's left.
  double yaw_deg = -10;
  /// The head's rotation about the x axis through `centre`, applied before the yaw;
  /// right-handed: + brings the forehead towards the camera (a nod down).
  double pitch_deg = 0;
  /// Scale at the depth of `centre`: 2 px/mm makes a 2 × 2 px point about 1 mm on the face
  /// (thesis 5.2.3).
  double px_per_mm = 2.0;
  /// The skull-frame point at the image centre (mm): below the nose tip and behind it, so that
  /// the image holds the face from the hairline to the chin and the top of the neck (fig. 5.2).
  Eigen::Vector3d centre{0, 20, 10};
  /// Distance of the perspective camera from `centre` (mm).
  double distance_mm = 1000;
};

/// The pinhole camera of a view (thesis eq. 1.1-1.5): P = K [R | −R t] with focal length
/// px_per_mm · distance_mm and the principal point at the image centre. Pixel (i, j) has its
/// centre at (u, v) = (i, j): the image spans u ∈ [−0.5, width − 0.5]. The renderers use the
/// same camera, so tracker::Project(ViewCamera(v).P, X) is where X is drawn.
tracker::Camera ViewCamera(const View& view);
/// The camera's position in the skull frame (mm).
Eigen::Vector3d ViewCameraPosition(const View& view);

/// Per-vertex outward normals of a mesh: normalised sums of the (area-weighted) normals of the
/// triangles around each vertex; a vertex of no triangle gets (0, 0, 0).
Eigen::Matrix3Xf VertexNormals(const Eigen::Matrix3Xf& vertices,
                               const std::vector<std::array<int, 3>>& triangles);

/// The points of a point-light frame (thesis 5.2.3).
struct PointLightPoints {
  /// Flesh points (mm, skull frame), drawn when they face the camera and are not hidden.
  Eigen::Matrix3Xd flesh;
  /// Their outward normals (one column per flesh point). Empty → the normal of the nearest
  /// vertex of the depth mesh. A zero column disables the facing test for that point.
  Eigen::Matrix3Xd normals;
  /// Depth-tested only (no facing test): the upper and lower incisor points, which show through
  /// the open mouth.
  Eigen::Matrix3Xd incisors;
};

/// Point-light options (thesis 5.2.3, fig. 5.1).
struct PointLightOptions {
  /// kPixel: every flesh point as a small square (the thesis's default); kClassic: about 30
  /// larger round dots on the lip contour, jaw line, chin and cheeks (fig. 5.1).
  enum class Layout { kPixel, kClassic };
  Layout layout = Layout::kPixel;
  static constexpr double kPixelDotPx = 2;    ///< 2 × 2 px ≈ 1 mm at 2 px/mm
  static constexpr double kClassicDotPx = 6;  ///< the large dots of the classic layout
  /// Dot side (square) or diameter (round) in px; 0 → kPixelDotPx or kClassicDotPx by layout.
  double dot_px = 0;
  /// If > 0, the dot size in mm on the face, converted with View::px_per_mm (overrides dot_px).
  double dot_mm = 0;
  core::Rgb colour{255, 255, 255};
  core::Rgb background{0, 0, 0};
  /// Each point is moved this far towards the camera before the depth test (its projection is
  /// unchanged), so that a point lying on the surface is not hidden by its own triangles. Dots
  /// larger than 1 mm get 2 × (radius − 0.5 mm) more, so that a large dot on a slope is whole.
  double depth_offset_mm = 1.0;
  bool draw_incisors = true;
  /// Throws InputError naming the field when a value is out of range.
  void Check() const;
};

/// Splits labelled points (a ShapeModel's or the virtual speaker's, tracker/model/
/// point_groups.h) into a point-light frame: the "upper_incisors" and "LT" points become the
/// incisors, the others the flesh points; kClassic keeps a sparse subset of the flesh (the lip
/// points named "lip_outer_*" every second one, the jaw line every second one, the chin every
/// fourth, the cheeks every eighth: about 30 points). `normals` may be empty (see
/// PointLightPoints::normals). Throws InputError for a size mismatch.
PointLightPoints SelectPointLightPoints(const std::vector<tracker::ModelPoint>& labels,
                                        const Eigen::Matrix3Xd& positions,
                                        const Eigen::Matrix3Xd& normals,
                                        PointLightOptions::Layout layout);

/// Studio lighting, directions in the viewer's frame (x to the image's right, y up, z towards
/// the viewer); they are normalised.
struct Lighting {
  Eigen::Vector3d key_direction{-0.45, 0.5, 0.75};  ///< key light from the upper left, in front
  double key_intensity = 0.75;
  Eigen::Vector3d fill_direction{0.6, 0.1, 0.8};  ///< softer fill from the right
  double fill_intensity = 0.3;
  double ambient = 0.18;
  double specular = 0.12;  ///< Blinn-Phong specular strength (key light only)
  double shininess = 24;
  core::Rgb background{0, 0, 0};
  /// Surface colour of the Gouraud renderer (0 … 1 grey).
  double grey = 0.8;
};

/// A bead glued on the face: a depth-tested flat disc facing the camera.
struct Bead {
  Eigen::Vector3d position;  ///< mm, skull frame
  double radius_mm = 1.5;
  core::Rgb colour{40, 70, 200};
};

/// Renders meshes and points with one offscreen GL context (reusable across frames: buffers are
/// allocated once per mesh topology; per frame only the vertex data are re-sent). Not
/// thread-safe: one Renderer per thread.
class Renderer {
 public:
  /// Creates the GL context of the view's size (GlContext::Create's errors).
  explicit Renderer(const View& view = {}, GlBackend backend = GlBackend::kAuto);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Changes the camera; a new size re-creates the context.
  void SetView(const View& view);
  const View& view() const { return view_; }
  std::string_view backend() const;

  /// The point-light face, exactly as thesis 5.2.3: pass 1 writes `depth_mesh` to the depth
  /// buffer only (colour writes off); pass 2 draws each flesh point facing the camera
  /// (normal · (camera − point) > 0) as a dot, depth-tested against pass 1, and the incisors
  /// (depth test only).
  core::Image PointLight(const RenderMesh& depth_mesh, const PointLightPoints& points,
                         const PointLightOptions& options = {});
  /// The Gouraud-shaded grey surface (per-vertex Lambert lighting, two-sided).
  core::Image Gouraud(const RenderMesh& mesh, const Lighting& lighting = {});
  /// Texture × vertex colour, lit per fragment (ambient + key + fill diffuse, Blinn-Phong
  /// specular of the key), then the beads as depth-tested discs.
  core::Image Textured(const RenderMesh& mesh, const Lighting& lighting = {},
                       const std::vector<Bead>& beads = {});

  struct Gpu;

 private:
  View view_;
  GlBackend backend_;
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<Gpu> gpu_;
};

}  // namespace plavis::stimuli
