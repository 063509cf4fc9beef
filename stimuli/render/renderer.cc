// The renderers of stimuli/render (renderer.h): GLSL 330 core shaders on stimuli/gl.

#include "stimuli/render/renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "core/error.h"
#include "stimuli/render/gl_program.h"
#include "stimuli/render/shaders.h"
#include "tracker/model/point_groups.h"

namespace plavis::stimuli {
namespace {

constexpr double kDegree = M_PI / 180;
// Depth range around `centre` (mm): the whole head fits in ±500 mm.
constexpr double kDepthHalfRange = 500;

Eigen::Matrix3d CamFromHeadRotation(const View& view) {
  // The viewer's frame has x right, y up, z towards the viewer; the camera's (eq. 1.1) has
  // x right, y down, z forward: D = diag(1, −1, −1).
  const Eigen::Matrix3d d = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return d * tracker::EulerRotation(view.pitch_deg * kDegree, view.yaw_deg * kDegree, 0);
}

// The GL clip matrix of a pinhole P (scaled so that its third row gives the depth along the
// optical axis) for a width × height window: pixel (i, j) has its centre at (u, v) = (i, j),
// i.e. at window coordinates (i + 0.5, height − j − 0.5) (GL's origin is bottom-left).
Eigen::Matrix4d ClipFromWorld(const tracker::Matrix34& p, int width, int height, double near_mm,
                              double far_mm) {
  Eigen::Matrix4d clip;
  const Eigen::RowVector4d p0 = p.row(0), p1 = p.row(1), p2 = p.row(2);
  clip.row(0) = (2.0 / width) * (p0 + 0.5 * p2) - p2;
  clip.row(1) = p2 - (2.0 / height) * (p1 + 0.5 * p2);
  const double a = (far_mm + near_mm) / (far_mm - near_mm);
  const double b = -2 * far_mm * near_mm / (far_mm - near_mm);
  clip.row(2) = a * p2 + Eigen::RowVector4d(0, 0, 0, b);
  clip.row(3) = p2;
  return clip;
}

// Buffers of one mesh topology on the GPU. Positions and normals are re-sent every frame;
// colours and texture coordinates only when they change.
struct GpuMesh {
  const GlFunctions* gl = nullptr;
  GLuint vao = 0, positions = 0, normals = 0, colours = 0, uv = 0, indices = 0;
  std::vector<std::array<int, 3>> triangles;
  Eigen::Index vertex_count = 0;
  Eigen::Matrix3Xf last_colours;
  Eigen::Matrix2Xf last_uv;
  std::uint64_t last_use = 0;
  ~GpuMesh() {
    if (gl == nullptr) return;
    const GLuint buffers[] = {positions, normals, colours, uv, indices};
    gl->DeleteBuffers(5, buffers);
    gl->DeleteVertexArrays(1, &vao);
  }
};

constexpr std::size_t kMeshCacheSize = 4;

}  // namespace

// Everything that lives in the GL context.
struct Renderer::Gpu {
  explicit Gpu(const GlFunctions& g)
      : gl(g),
        depth(g, shaders::kDepthVs, shaders::kDepthFs, "depth"),
        points(g, shaders::kPointsVs, shaders::kPointsFs, "point"),
        gouraud(g,
                std::string("#version 330 core\n") + shaders::kLightingGlsl + shaders::kGouraudVs,
                shaders::kGouraudFs, "Gouraud"),
        textured(g, shaders::kTexturedVs,
                 std::string("#version 330 core\n") + shaders::kLightingGlsl + shaders::kTexturedFs,
                 "textured") {
    gl.GenVertexArrays(1, &points_vao);
    gl.GenBuffers(1, &points_vbo);
    gl.GenTextures(1, &texture);
    PLAVIS_GL_CHECK(gl, "creating the renderer's buffers");
  }
  ~Gpu() {
    meshes.clear();
    gl.DeleteBuffers(1, &points_vbo);
    gl.DeleteVertexArrays(1, &points_vao);
    gl.DeleteTextures(1, &texture);
  }
  GpuMesh& Upload(const RenderMesh& mesh, const Eigen::Matrix3Xf& normals);
  void UploadTexture(const core::Image& image);
  void DrawPoints(const std::vector<float>& interleaved);

  const GlFunctions& gl;
  GlProgram depth, points, gouraud, textured;
  std::vector<std::unique_ptr<GpuMesh>> meshes;
  std::uint64_t frame = 0;
  GLuint points_vao = 0, points_vbo = 0, texture = 0;
  core::Image texture_copy;  // what the texture object holds
};

namespace {

void CheckMesh(const RenderMesh& mesh) {
  const Eigen::Index n = mesh.vertices.cols();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k : mesh.triangles[t]) {
      if (k < 0 || k >= n) {
        throw core::InputError("RenderMesh: triangle " + std::to_string(t) + " has vertex " +
                               std::to_string(k) + ", expected 0 to " + std::to_string(n - 1));
      }
    }
  }
  auto check_cols = [&](Eigen::Index cols, const char* field) {
    if (cols != 0 && cols != n) {
      throw core::InputError("RenderMesh: " + std::string(field) + " has " + std::to_string(cols) +
                             " columns, expected " + std::to_string(n) +
                             " (one per vertex) or none");
    }
  };
  check_cols(mesh.normals.cols(), "normals");
  check_cols(mesh.colours.cols(), "colours");
  check_cols(mesh.uv.cols(), "uv");
}

template <typename Matrix>
bool SameMatrix(const Matrix& a, const Matrix& b) {
  return a.cols() == b.cols() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

}  // namespace

GpuMesh& Renderer::Gpu::Upload(const RenderMesh& mesh, const Eigen::Matrix3Xf& normals) {
  ++frame;
  GpuMesh* slot = nullptr;
  for (auto& m : meshes) {
    if (m->vertex_count == mesh.vertices.cols() && m->triangles == mesh.triangles) {
      slot = m.get();
      break;
    }
  }
  const auto bytes3 = static_cast<GLsizeiptr>(sizeof(float) * 3 * mesh.vertices.cols());
  if (slot == nullptr) {
    if (meshes.size() >= kMeshCacheSize) {
      auto oldest = std::min_element(meshes.begin(), meshes.end(),
                                     [](auto& a, auto& b) { return a->last_use < b->last_use; });
      meshes.erase(oldest);
    }
    auto m = std::make_unique<GpuMesh>();
    m->gl = &gl;
    m->triangles = mesh.triangles;
    m->vertex_count = mesh.vertices.cols();
    gl.GenVertexArrays(1, &m->vao);
    gl.BindVertexArray(m->vao);
    GLuint* buffers[] = {&m->positions, &m->normals, &m->colours, &m->uv, &m->indices};
    for (GLuint* b : buffers) gl.GenBuffers(1, b);
    gl.BindBuffer(GL_ARRAY_BUFFER, m->positions);
    gl.BufferData(GL_ARRAY_BUFFER, bytes3, nullptr, GL_DYNAMIC_DRAW);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    gl.EnableVertexAttribArray(0);
    gl.BindBuffer(GL_ARRAY_BUFFER, m->normals);
    gl.BufferData(GL_ARRAY_BUFFER, bytes3, nullptr, GL_DYNAMIC_DRAW);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    gl.EnableVertexAttribArray(1);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m->indices);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(sizeof(int) * 3 * mesh.triangles.size()),
                  mesh.triangles.data(), GL_STATIC_DRAW);
    meshes.push_back(std::move(m));
    slot = meshes.back().get();
  }
  slot->last_use = frame;
  gl.BindVertexArray(slot->vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, slot->positions);
  gl.BufferSubData(GL_ARRAY_BUFFER, 0, bytes3, mesh.vertices.data());
  gl.BindBuffer(GL_ARRAY_BUFFER, slot->normals);
  gl.BufferSubData(GL_ARRAY_BUFFER, 0, bytes3, normals.data());
  if (mesh.colours.cols() == 0) {
    gl.DisableVertexAttribArray(2);
    gl.VertexAttrib3f(2, 1, 1, 1);
  } else {
    if (!SameMatrix(mesh.colours, slot->last_colours)) {
      gl.BindBuffer(GL_ARRAY_BUFFER, slot->colours);
      gl.BufferData(GL_ARRAY_BUFFER, bytes3, mesh.colours.data(), GL_STATIC_DRAW);
      slot->last_colours = mesh.colours;
    }
    gl.BindBuffer(GL_ARRAY_BUFFER, slot->colours);
    gl.VertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    gl.EnableVertexAttribArray(2);
  }
  if (mesh.uv.cols() == 0) {
    gl.DisableVertexAttribArray(3);
  } else {
    if (!SameMatrix(mesh.uv, slot->last_uv)) {
      gl.BindBuffer(GL_ARRAY_BUFFER, slot->uv);
      gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sizeof(float) * mesh.uv.size()),
                    mesh.uv.data(), GL_STATIC_DRAW);
      slot->last_uv = mesh.uv;
    }
    gl.BindBuffer(GL_ARRAY_BUFFER, slot->uv);
    gl.VertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    gl.EnableVertexAttribArray(3);
  }
  PLAVIS_GL_CHECK(gl, "uploading a mesh");
  return *slot;
}

void Renderer::Gpu::UploadTexture(const core::Image& image) {
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, texture);
  if (image.width == texture_copy.width && image.height == texture_copy.height &&
      std::memcmp(image.pixels.data(), texture_copy.pixels.data(),
                  sizeof(core::Rgb) * image.pixels.size()) == 0) {
    return;
  }
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // Row 0 of the image (its top) is the texture's t = 0: uv (0, 0) is the top-left pixel.
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, image.width, image.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                image.pixels.data());
  gl.GenerateMipmap(GL_TEXTURE_2D);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  PLAVIS_GL_CHECK(gl, "uploading the texture");
  texture_copy = image;
}

void Renderer::Gpu::DrawPoints(const std::vector<float>& interleaved) {
  // Seven floats per point: position (3), colour (3), size in px (1).
  constexpr GLsizei kStride = 7 * sizeof(float);
  gl.BindVertexArray(points_vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, points_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sizeof(float) * interleaved.size()),
                interleaved.data(), GL_STREAM_DRAW);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, kStride, nullptr);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, kStride,
                         reinterpret_cast<const void*>(3 * sizeof(float)));
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, kStride,
                         reinterpret_cast<const void*>(6 * sizeof(float)));
  gl.EnableVertexAttribArray(2);
  gl.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(interleaved.size() / 7));
  PLAVIS_GL_CHECK(gl, "drawing points");
}

tracker::Camera ViewCamera(const View& view) {
  tracker::Intrinsics k;
  k.alpha_u = k.alpha_v = view.px_per_mm * view.distance_mm;
  k.u0 = (view.width - 1) / 2.0;
  k.v0 = (view.height - 1) / 2.0;
  tracker::Camera camera;
  camera.name = "view";
  camera.P = tracker::ProjectionMatrix(k, CamFromHeadRotation(view), ViewCameraPosition(view));
  camera.width = view.width;
  camera.height = view.height;
  return camera;
}

Eigen::Vector3d ViewCameraPosition(const View& view) {
  // x_cam = R (X − centre) + (0, 0, d) vanishes at X = centre − Rᵀ (0, 0, d).
  return view.centre -
         CamFromHeadRotation(view).transpose() * Eigen::Vector3d(0, 0, view.distance_mm);
}

Eigen::Matrix3Xf VertexNormals(const Eigen::Matrix3Xf& vertices,
                               const std::vector<std::array<int, 3>>& triangles) {
  Eigen::Matrix3Xf normals = Eigen::Matrix3Xf::Zero(3, vertices.cols());
  for (const auto& t : triangles) {
    const Eigen::Vector3f a = vertices.col(t[0]), b = vertices.col(t[1]), c = vertices.col(t[2]);
    const Eigen::Vector3f n = (b - a).cross(c - a);  // |n| = twice the area: area-weighted
    for (int k : t) normals.col(k) += n;
  }
  for (Eigen::Index i = 0; i < normals.cols(); ++i) {
    const float length = normals.col(i).norm();
    if (length > 0) normals.col(i) /= length;
  }
  return normals;
}

void PointLightOptions::Check() const {
  if (dot_px < 0 || dot_px > 64) {
    throw core::InputError("point-light option dot_px = " + std::to_string(dot_px) +
                           ": expected 0 (the layout's default) to 64 px");
  }
  if (dot_mm < 0 || dot_mm > 30) {
    throw core::InputError("point-light option dot_mm = " + std::to_string(dot_mm) +
                           ": expected 0 (use dot_px) to 30 mm");
  }
  if (depth_offset_mm < 0 || depth_offset_mm > 20) {
    throw core::InputError("point-light option depth_offset_mm = " +
                           std::to_string(depth_offset_mm) + ": expected 0 to 20 mm");
  }
}

PointLightPoints SelectPointLightPoints(const std::vector<tracker::ModelPoint>& labels,
                                        const Eigen::Matrix3Xd& positions,
                                        const Eigen::Matrix3Xd& normals,
                                        PointLightOptions::Layout layout) {
  const auto n = static_cast<Eigen::Index>(labels.size());
  if (positions.cols() != n || (normals.cols() != 0 && normals.cols() != n)) {
    throw core::InputError("point-light points: " + std::to_string(positions.cols()) +
                           " positions and " + std::to_string(normals.cols()) + " normals for " +
                           std::to_string(n) +
                           " labelled points (expected as many, or no normals)");
  }
  std::vector<int> flesh, incisors;
  // Counters of the classic layout's groups: a point is kept when its rank in the first of its
  // groups is a multiple of the group's stride.
  int lips = 0, jaw = 0, chin = 0, cheek = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const tracker::ModelPoint& p = labels[i];
    if (p.InGroup(tracker::groups::kUpperIncisors) || p.InGroup(tracker::groups::kLowerIncisors)) {
      incisors.push_back(static_cast<int>(i));
      continue;
    }
    bool keep = true;
    if (layout == PointLightOptions::Layout::kClassic) {
      if (p.InGroup(tracker::groups::kLips)) {
        keep = p.name.rfind("lip_outer_", 0) == 0 && lips++ % 2 == 0;
      } else if (p.InGroup(tracker::groups::kJawLine)) {
        keep = jaw++ % 2 == 0;
      } else if (p.InGroup("chin")) {
        keep = chin++ % 4 == 0;
      } else if (p.InGroup("cheek")) {
        keep = cheek++ % 8 == 0;
      } else {
        keep = false;
      }
    }
    if (keep) flesh.push_back(static_cast<int>(i));
  }
  PointLightPoints out;
  out.flesh.resize(3, static_cast<Eigen::Index>(flesh.size()));
  if (normals.cols() != 0) out.normals.resize(3, out.flesh.cols());
  for (std::size_t k = 0; k < flesh.size(); ++k) {
    out.flesh.col(k) = positions.col(flesh[k]);
    if (normals.cols() != 0) out.normals.col(k) = normals.col(flesh[k]);
  }
  out.incisors.resize(3, static_cast<Eigen::Index>(incisors.size()));
  for (std::size_t k = 0; k < incisors.size(); ++k)
    out.incisors.col(k) = positions.col(incisors[k]);
  return out;
}

Renderer::Renderer(const View& view, GlBackend backend) : view_(view), backend_(backend) {
  SetView(view);
}

Renderer::~Renderer() {
  if (!context_) return;
  if (context_->TryMakeCurrent()) {
    gpu_.reset();
  } else {
    // Destroyed on another thread than its own, where the context cannot be made current:
    // its GL objects go with the context; the small CPU-side table is abandoned rather than
    // calling GL without a context (destructors never throw).
    (void)gpu_.release();
  }
}

void Renderer::SetView(const View& view) {
  if (view.px_per_mm <= 0 || view.distance_mm <= kDepthHalfRange / 5) {
    throw core::InputError("view: px_per_mm = " + std::to_string(view.px_per_mm) +
                           " and distance_mm = " + std::to_string(view.distance_mm) +
                           ": expected px_per_mm > 0 and distance_mm > 100");
  }
  if (!context_ || context_->width() != view.width || context_->height() != view.height) {
    if (context_) {
      context_->MakeCurrent();
      gpu_.reset();
      context_.reset();
    }
    context_ = GlContext::Create(view.width, view.height, backend_);
    gpu_ = std::make_unique<Gpu>(context_->gl());
  }
  view_ = view;
}

std::string_view Renderer::backend() const { return context_->backend(); }

namespace {

struct Frame {
  Eigen::Matrix4d clip_from_world;
  Eigen::Matrix4d cam_from_world;
  Eigen::Vector3d camera;
  double focal_px;
};

Frame FrameOf(const View& view) {
  const tracker::Camera camera = ViewCamera(view);
  Frame f;
  const double near_mm = std::max(1.0, view.distance_mm - kDepthHalfRange);
  f.clip_from_world =
      ClipFromWorld(camera.P, view.width, view.height, near_mm, view.distance_mm + kDepthHalfRange);
  f.cam_from_world.setIdentity();
  const Eigen::Matrix3d r = CamFromHeadRotation(view);
  f.cam_from_world.topLeftCorner<3, 3>() = r;
  f.cam_from_world.topRightCorner<3, 1>() =
      -r * view.centre + Eigen::Vector3d(0, 0, view.distance_mm);
  f.camera = ViewCameraPosition(view);
  f.focal_px = view.px_per_mm * view.distance_mm;
  return f;
}

void BeginFrame(const GlFunctions& gl, core::Rgb background) {
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_TRUE);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.Enable(GL_PROGRAM_POINT_SIZE);
  gl.ClearColor(background.r / 255.0f, background.g / 255.0f, background.b / 255.0f, 1);
  gl.ClearDepth(1);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void AppendPoint(std::vector<float>* out, const Eigen::Vector3d& p, core::Rgb c, double size) {
  out->insert(out->end(),
              {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
               c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, static_cast<float>(size)});
}

void SetLighting(const GlProgram& program, const Lighting& lighting) {
  // Viewer frame (x right, y up, z to the viewer) → camera frame (x right, y down, z forward).
  const Eigen::Vector3d to_camera(1, -1, -1);
  program.SetVector("key_dir", lighting.key_direction.normalized().cwiseProduct(to_camera));
  program.SetVector("fill_dir", lighting.fill_direction.normalized().cwiseProduct(to_camera));
  program.SetFloat("key", lighting.key_intensity);
  program.SetFloat("fill", lighting.fill_intensity);
  program.SetFloat("ambient", lighting.ambient);
  program.SetFloat("specular", lighting.specular);
  program.SetFloat("shininess", lighting.shininess);
}

void DrawMesh(const GlFunctions& gl, const GpuMesh& mesh) {
  gl.BindVertexArray(mesh.vao);
  gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * mesh.triangles.size()), GL_UNSIGNED_INT,
                  nullptr);
}

}  // namespace

core::Image Renderer::PointLight(const RenderMesh& depth_mesh, const PointLightPoints& points,
                                 const PointLightOptions& options) {
  options.Check();
  CheckMesh(depth_mesh);
  if (points.normals.cols() != 0 && points.normals.cols() != points.flesh.cols()) {
    throw core::InputError("point-light points: " + std::to_string(points.normals.cols()) +
                           " normals for " + std::to_string(points.flesh.cols()) +
                           " flesh points (expected as many, or none)");
  }
  context_->MakeCurrent();
  const GlFunctions& gl = context_->gl();
  const Frame frame = FrameOf(view_);
  const Eigen::Matrix3Xf mesh_normals =
      depth_mesh.normals.cols() != 0 ? depth_mesh.normals
                                     : VertexNormals(depth_mesh.vertices, depth_mesh.triangles);
  BeginFrame(gl, options.background);
  // Pass 1: depth only.
  GpuMesh& mesh = gpu_->Upload(depth_mesh, mesh_normals);
  gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  gpu_->depth.Use();
  gpu_->depth.SetMatrix("clip_from_world", frame.clip_from_world);
  DrawMesh(gl, mesh);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  // Pass 2: the facing flesh points and the incisors.
  const bool classic = options.layout == PointLightOptions::Layout::kClassic;
  const double size = options.dot_mm > 0   ? options.dot_mm * view_.px_per_mm
                      : options.dot_px > 0 ? options.dot_px
                      : classic            ? PointLightOptions::kClassicDotPx
                                           : PointLightOptions::kPixelDotPx;
  std::vector<float> dots;
  dots.reserve(7 * (points.flesh.cols() + points.incisors.cols()));
  for (Eigen::Index i = 0; i < points.flesh.cols(); ++i) {
    const Eigen::Vector3d p = points.flesh.col(i);
    Eigen::Vector3d n;
    if (points.normals.cols() != 0) {
      n = points.normals.col(i);
    } else if (depth_mesh.vertices.cols() != 0) {
      Eigen::Index nearest = 0;
      (depth_mesh.vertices.colwise() - p.cast<float>()).colwise().squaredNorm().minCoeff(&nearest);
      n = mesh_normals.col(nearest).cast<double>();
    } else {
      n.setZero();
    }
    if (!n.isZero() && n.dot(frame.camera - p) <= 0) continue;
    AppendPoint(&dots, p, options.colour, size);
  }
  if (options.draw_incisors) {
    for (Eigen::Index i = 0; i < points.incisors.cols(); ++i) {
      AppendPoint(&dots, points.incisors.col(i), options.colour, size);
    }
  }
  gpu_->points.Use();
  gpu_->points.SetMatrix("clip_from_world", frame.clip_from_world);
  gpu_->points.SetVector("camera", frame.camera);
  // A large dot is a disc standing on the skin: on a sloped surface its far side would sink
  // into the skin, so the offset grows with the dot's radius beyond that of a 1 mm dot.
  const double radius_mm = size / (2 * view_.px_per_mm);
  gpu_->points.SetFloat("offset_mm", options.depth_offset_mm + 2 * std::max(0.0, radius_mm - 0.5));
  gpu_->points.SetInt("round_dots", classic ? 1 : 0);
  if (!dots.empty()) gpu_->DrawPoints(dots);
  return context_->ReadPixels();
}

core::Image Renderer::Gouraud(const RenderMesh& mesh, const Lighting& lighting) {
  CheckMesh(mesh);
  context_->MakeCurrent();
  const GlFunctions& gl = context_->gl();
  const Frame frame = FrameOf(view_);
  BeginFrame(gl, lighting.background);
  GpuMesh& gpu_mesh = gpu_->Upload(
      mesh, mesh.normals.cols() != 0 ? mesh.normals : VertexNormals(mesh.vertices, mesh.triangles));
  gpu_->gouraud.Use();
  gpu_->gouraud.SetMatrix("clip_from_world", frame.clip_from_world);
  gpu_->gouraud.SetMatrix("cam_from_world", frame.cam_from_world);
  gpu_->gouraud.SetFloat("grey", lighting.grey);
  SetLighting(gpu_->gouraud, lighting);
  DrawMesh(gl, gpu_mesh);
  PLAVIS_GL_CHECK(gl, "Gouraud rendering");
  return context_->ReadPixels();
}

core::Image Renderer::Textured(const RenderMesh& mesh, const Lighting& lighting,
                               const std::vector<Bead>& beads) {
  CheckMesh(mesh);
  context_->MakeCurrent();
  const GlFunctions& gl = context_->gl();
  const Frame frame = FrameOf(view_);
  BeginFrame(gl, lighting.background);
  GpuMesh& gpu_mesh = gpu_->Upload(
      mesh, mesh.normals.cols() != 0 ? mesh.normals : VertexNormals(mesh.vertices, mesh.triangles));
  const bool has_texture = mesh.texture != nullptr && mesh.uv.cols() != 0;
  if (has_texture) gpu_->UploadTexture(*mesh.texture);
  gpu_->textured.Use();
  gpu_->textured.SetMatrix("clip_from_world", frame.clip_from_world);
  gpu_->textured.SetMatrix("cam_from_world", frame.cam_from_world);
  gpu_->textured.SetInt("tex", 0);
  gpu_->textured.SetInt("has_texture", has_texture ? 1 : 0);
  SetLighting(gpu_->textured, lighting);
  if (mesh.closed) {
    gl.Enable(GL_CULL_FACE);
    gl.CullFace(GL_BACK);
  }
  DrawMesh(gl, gpu_mesh);
  if (mesh.closed) gl.Disable(GL_CULL_FACE);
  if (!beads.empty()) {
    std::vector<float> discs;
    double offset = 0;
    for (const Bead& b : beads) {
      // Diameter on screen at the bead's depth (pinhole, eq. 1.5).
      const double depth = (frame.cam_from_world * b.position.homogeneous()).z();
      if (depth <= 0) continue;
      AppendPoint(&discs, b.position, b.colour, 2 * b.radius_mm * frame.focal_px / depth);
      offset = std::max(offset, b.radius_mm);
    }
    gpu_->points.Use();
    gpu_->points.SetMatrix("clip_from_world", frame.clip_from_world);
    gpu_->points.SetVector("camera", frame.camera);
    gpu_->points.SetFloat("offset_mm", offset);
    gpu_->points.SetInt("round_dots", 1);
    if (!discs.empty()) gpu_->DrawPoints(discs);
  }
  PLAVIS_GL_CHECK(gl, "textured rendering");
  return context_->ReadPixels();
}

}  // namespace plavis::stimuli
