#pragma once
// From a recording session (docs/FORMATS.md "Recording session": labelled views of a
// calibration object and of the visemes) to the speaker's shape model, as the thesis does
// (chapter 1): calibrate every view (1.3.2), triangulate every point (1.4.1), remove the head
// motion with the rigid points (1.4.2), express everything in the skull frame of a reference
// posture, run the guided factor analysis (1.5), and measure it all (1.6).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/json.h"
#include "tracker/build/build_report.h"  // WriteModelFolder
#include "tracker/build/calibration.h"
#include "tracker/build/guided_pca.h"
#include "tracker/build/session_reader.h"  // SessionData, ReadSession
#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

struct BuildOptions {
  CalibrationOptions calibration;
  /// The posture that defines the skull frame; empty = "rest" if filmed, else the first viseme.
  std::string reference_viseme;
  bool quiet = false;
  /// Throws core::InputError naming the field at fault (the calibration's).
  void Check() const;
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

}  // namespace plavis::tracker
