#pragma once
// Videos of a shape model animated by a parameter trajectory: the point-light face of the plf
// condition (thesis section 5.2.3), the Gouraud-shaded surface and a lit, coloured surface; and
// `plavis render TRAJ.tsv --model MODEL --style ...`.

#include <Eigen/Core>
#include <filesystem>
#include <string_view>
#include <vector>

#include "core/image.h"
#include "stimuli/audio/audio.h"
#include "stimuli/av/video_encoder.h"
#include "stimuli/render/renderer.h"
#include "tracker/model/face_mesh.h"
#include "tracker/model/shape_model.h"
#include "tracker/model/trajectory.h"

namespace plavis::stimuli {

enum class ModelStyle { kPointLight, kGouraud, kTextured };
/// "plf" | "gouraud" | "textured"; InputError naming `option` otherwise.
ModelStyle ParseModelStyle(std::string_view text, std::string_view option);

struct ModelVideoOptions {
  ModelStyle style = ModelStyle::kPointLight;
  View view;                      ///< the thesis's presentation: 384 × 576, face turned −10°
  PointLightOptions point_light;  ///< dense 2 × 2 px points by default
  Lighting lighting;
  /// Apply each frame's head pose (t, r) to the model's points: the ground truth's pose puts
  /// the model where the speaker's head was, so that the plf face lines up with the natural
  /// video. False: the model stays in its skull frame.
  bool apply_pose = true;
};

/// Renders frames of one model with one GL context (one per thread).
class ModelFrameRenderer {
 public:
  ModelFrameRenderer(const tracker::ShapeModel& model, const tracker::FaceMesh& mesh,
                     const ModelVideoOptions& options);
  /// The frame of parameters α (in σ) and head pose.
  core::Image Frame(const Eigen::VectorXd& alpha, const tracker::RigidMotion& pose);
  const ModelVideoOptions& options() const { return options_; }

 private:
  const tracker::ShapeModel& model_;
  ModelVideoOptions options_;
  RenderMesh mesh_;
  Renderer renderer_;
};

/// α and pose of a trajectory at time t (s): linear interpolation between the two frames
/// around t (angles interpolated component-wise: they change little between frames); before
/// the first frame and after the last, that frame's values (the silent posture around a take).
void SampleTrajectory(const tracker::Trajectory& trajectory, double t, Eigen::VectorXd* alpha,
                      tracker::RigidMotion* pose);

/// The frames at t0 + k / fps, k = 0 … frames − 1.
std::vector<core::Image> RenderTrajectoryFrames(ModelFrameRenderer& renderer,
                                                const tracker::Trajectory& trajectory, double t0,
                                                int frames, double fps);

struct TrajectoryVideoOptions {
  ModelVideoOptions model;
  VideoOptions video;
  bool quiet = false;
};

/// `plavis render`: one frame per trajectory frame at the trajectory's own (constant, integer)
/// frame rate, muxed with `audio` if given (the trajectory's times are on the audio's clock:
/// its first sample is heard at trajectory time 0, e.g. after the lead of `speaker record`). The
/// container follows the extension of `out` (.mp4 or .webm). InputError: a NaN in the trajectory
/// (ReadTrajectory), parameters that are not the model's, a frame rate that is not a whole number
/// of Hz, an audio longer than the trajectory (by more than one frame), another extension.
void RenderTrajectoryVideo(const tracker::ShapeModel& model, const tracker::FaceMesh& mesh,
                           const tracker::Trajectory& trajectory, const Audio* audio,
                           const TrajectoryVideoOptions& options, const std::filesystem::path& out);

/// The container of a stimulus path by its extension; InputError naming the path otherwise.
Container ContainerOfPath(const std::filesystem::path& path);

}  // namespace plavis::stimuli
