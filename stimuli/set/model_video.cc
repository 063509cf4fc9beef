#include "stimuli/set/model_video.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "stimuli/av/stimulus_writer.h"

namespace plavis::stimuli {
namespace {

RenderMesh MakeRenderMesh(const tracker::ShapeModel& model, const tracker::FaceMesh& mesh) {
  RenderMesh m;
  m.triangles = mesh.triangles;
  const int n = model.point_count();
  m.colours.resize(3, n);
  for (int i = 0; i < n; ++i) {
    // A lit skin tone, the lips red (the model has no texture: its points carry no image).
    const bool lip = model.points()[i].InGroup("lips");
    m.colours.col(i) =
        lip ? Eigen::Vector3f(0.66f, 0.30f, 0.30f) : Eigen::Vector3f(0.86f, 0.68f, 0.58f);
  }
  return m;
}

}  // namespace

ModelStyle ParseModelStyle(std::string_view text, std::string_view option) {
  if (text == "plf") return ModelStyle::kPointLight;
  if (text == "gouraud") return ModelStyle::kGouraud;
  if (text == "textured") return ModelStyle::kTextured;
  throw core::InputError(std::string(option) + ": expected plf, gouraud or textured, got '" +
                         std::string(text) + "'");
}

Container ContainerOfPath(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  for (Container container : kContainers)
    if (ext == "." + std::string(ContainerName(container))) return container;
  throw core::InputError(path.string() + ": expected a .mp4 or .webm file name");
}

ModelFrameRenderer::ModelFrameRenderer(const tracker::ShapeModel& model,
                                       const tracker::FaceMesh& mesh,
                                       const ModelVideoOptions& options)
    : model_(model),
      options_(options),
      mesh_(MakeRenderMesh(model, mesh)),
      renderer_(options.view) {
  options_.point_light.Check();
}

core::Image ModelFrameRenderer::Frame(const Eigen::VectorXd& alpha,
                                      const tracker::RigidMotion& pose) {
  Eigen::Matrix3Xd points = model_.SynthesizePoints(alpha);  // eq. 1.11
  if (options_.apply_pose) {
    const Eigen::Matrix3d r = pose.Rotation();  // eq. 1.8
    points = (r * points).colwise() + pose.t;
  }
  mesh_.vertices = points.cast<float>();
  mesh_.normals = VertexNormals(mesh_.vertices, mesh_.triangles);
  switch (options_.style) {
    case ModelStyle::kPointLight: {
      const PointLightPoints p = SelectPointLightPoints(
          model_.points(), points, mesh_.normals.cast<double>(), options_.point_light.layout);
      return renderer_.PointLight(mesh_, p, options_.point_light);
    }
    case ModelStyle::kGouraud:
      return renderer_.Gouraud(mesh_, options_.lighting);
    case ModelStyle::kTextured:
      return renderer_.Textured(mesh_, options_.lighting);
  }
  throw core::Error("unknown model style");
}

void SampleTrajectory(const tracker::Trajectory& trajectory, double t, Eigen::VectorXd* alpha,
                      tracker::RigidMotion* pose) {
  const auto& f = trajectory.frames;
  if (f.empty()) throw core::InputError("trajectory: no frame");
  if (t <= f.front().time_s) {
    *alpha = f.front().alpha;
    *pose = f.front().pose;
    return;
  }
  if (t >= f.back().time_s) {
    *alpha = f.back().alpha;
    *pose = f.back().pose;
    return;
  }
  const auto it =
      std::upper_bound(f.begin(), f.end(), t,
                       [](double x, const tracker::TrajectoryFrame& fr) { return x < fr.time_s; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double w = (t - a.time_s) / (b.time_s - a.time_s);
  *alpha = (1 - w) * a.alpha + w * b.alpha;
  pose->t = (1 - w) * a.pose.t + w * b.pose.t;
  pose->r = (1 - w) * a.pose.r + w * b.pose.r;
}

std::vector<core::Image> RenderTrajectoryFrames(ModelFrameRenderer& renderer,
                                                const tracker::Trajectory& trajectory, double t0,
                                                int frames, double fps) {
  std::vector<core::Image> out;
  out.reserve(frames);
  Eigen::VectorXd alpha;
  tracker::RigidMotion pose;
  for (int k = 0; k < frames; ++k) {
    SampleTrajectory(trajectory, t0 + k / fps, &alpha, &pose);
    out.push_back(renderer.Frame(alpha, pose));
  }
  return out;
}

void RenderTrajectoryVideo(const tracker::ShapeModel& model, const tracker::FaceMesh& mesh,
                           const tracker::Trajectory& trajectory, const Audio* audio,
                           const TrajectoryVideoOptions& options,
                           const std::filesystem::path& out) {
  const Container container = ContainerOfPath(out);
  if (trajectory.parameters != model.parameter_names())
    throw core::InputError("trajectory: its parameter columns are not the model's (" +
                           std::to_string(trajectory.parameters.size()) + " columns)");
  const double rate = trajectory.FrameRate();
  const int fps = static_cast<int>(std::lround(rate));
  if (std::abs(rate - fps) > 1e-6 * rate)
    throw core::InputError("trajectory: frame rate " + std::to_string(rate) +
                           " Hz is not a whole number of frames per second");
  const int frames = static_cast<int>(trajectory.frames.size());
  const double t0 = trajectory.frames.front().time_s;
  // The trajectory's times are on the audio's clock (0 = the audio's first sample): its last
  // frame must not end before the audio does.
  const double end = t0 + double(frames) / fps;
  if (audio && audio->duration_s() > end + 1.0 / fps)
    throw core::InputError("trajectory (" + std::to_string(frames) + " frames, ending at " +
                           std::to_string(end) + " s) is shorter than its audio (" +
                           std::to_string(audio->duration_s()) + " s)");
  ModelFrameRenderer renderer(model, mesh, options.model);
  VideoEncoder encoder(container, options.model.view.width, options.model.view.height, {fps, 1},
                       options.video);
  core::Progress progress("render " + out.filename().string(), frames, options.quiet);
  Eigen::VectorXd alpha;
  tracker::RigidMotion pose;
  for (int k = 0; k < frames; ++k) {
    SampleTrajectory(trajectory, t0 + double(k) / fps, &alpha, &pose);
    encoder.Add(renderer.Frame(alpha, pose));
    progress.Update(k + 1);
  }
  progress.Finish();
  const EncodedVideo video = encoder.Finish();
  if (audio) {
    AudioInput input{audio->samples.data(), audio->samples.size(), audio->sample_rate, -t0};
    WriteStimulus(out, video, &input);
  } else {
    WriteStimulus(out, video, nullptr);
  }
}

}  // namespace plavis::stimuli
