#pragma once
// A recording session as read from its folder (docs/FORMATS.md "Recording session"):
// session.json (the cameras), points.tsv, calibration/{object,labels}.tsv, visemes.tsv,
// labels.tsv and, when the virtual studio wrote it, the ground truth under truth/.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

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

}  // namespace plavis::tracker
