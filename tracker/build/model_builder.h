#pragma once
// From a recording session (docs/FORMATS.md "Recording session": labelled views of a
// calibration object and of the visemes) to the speaker's shape model, as the thesis does
// (chapter 1): calibrate every view (1.3.2), triangulate every point (1.4.1), remove the head
// motion with the rigid points (1.4.2), express everything in the skull frame of a reference
// posture, run the guided factor analysis (1.5), and measure it all (1.6).

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json.h"
#include "tracker/build/calibration.h"
#include "tracker/build/guided_pca.h"
#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

/// One 2D label.
struct Label {
  int camera = -1;  ///< index into SessionData::cameras
  int point = -1;   ///< index into SessionData::points
  Eigen::Vector2d uv;
};

/// A recording session as read from its folder.
struct SessionData {
  std::filesystem::path dir;
  std::vector<Camera> cameras;  ///< names and sizes; P unknown (zero) until calibrated
  std::vector<ModelPoint> points;
  std::vector<std::string> object_beads;
  Eigen::Matrix3Xd object_positions;  ///< calibration object, mm
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>>
      calibration_labels;  ///< per camera: (bead, uv)
  std::vector<std::string> visemes;
  std::vector<std::vector<Label>> labels;  ///< per viseme
  /// Ground truth, when the folder has truth/ (the virtual studio writes it; labs do not).
  struct Truth {
    std::vector<Matrix34> cameras;
    std::vector<Eigen::Matrix3Xd> points_in_skull;  ///< per viseme
    std::vector<RigidMotion> world_from_skull;      ///< per viseme
    std::vector<std::string> control_names;
    Eigen::MatrixXd controls;  ///< visemes × controls
  };
  std::optional<Truth> truth;
};

/// Reads and validates a session folder. Throws InputError naming the file, line and field of
/// anything malformed (unknown camera, point or viseme; non-numeric or NaN coordinates; ...).
SessionData ReadSession(const std::filesystem::path& dir);

struct BuildOptions {
  CalibrationOptions calibration;
  /// The posture that defines the skull frame; empty = "rest" if filmed, else the first viseme.
  std::string reference_viseme;
  bool quiet = false;
  bool Check(std::string* error) const;
};

struct BuildResult {
  GuidedPcaResult pca;
  std::vector<CalibrationResult> calibration;  ///< per camera
  Eigen::MatrixXd data;                        ///< visemes × 3N, skull frame, mm
  std::vector<RigidMotion> world_from_skull;   ///< per viseme, estimated
  std::vector<Eigen::Matrix3Xd> world_points;  ///< per viseme, triangulated
  core::Json report;                           ///< build-report.json
};

/// Builds the model. Throws InputError naming the camera, point or viseme at fault: fewer than
/// 6 calibration labels or coplanar beads for a camera, a point seen in fewer than two views
/// in a viseme, no "upper_incisors" or too few "rigid" points, a group of the guided analysis
/// with no point.
BuildResult BuildModel(const SessionData& session, const BuildOptions& options = {});

/// Writes MODEL/: the shape model (model.json, mean.tsv, modes.tsv), build-report.json,
/// build-report.html and nomograms/*.png — atomically.
void WriteModelFolder(const BuildResult& result, const SessionData& session,
                      const std::filesystem::path& dir);

}  // namespace plavis::tracker
