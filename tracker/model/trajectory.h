#pragma once
// Parameter trajectories: the model's parameters α and the head pose per video frame, the
// output of the tracker and of the ground-truth inversion (tracker/fit), the input of the
// point-light renderer. One TSV file (ARCHITECTURE.md, "parameter trajectories"):
//
//   time_s  frame  jaw1 lips1 lips2 lips3 lips4 jaw2 lar1  tx ty tz  rx ry rz  cost  evals
//
// The parameter columns are the model's parameter names, in its order (α in units of σ);
// t in mm and r in DEGREES (Euler angles of eq. 1.2, R = Rz Ry Rx, X_world = R X_skull + t),
// `cost` = RMS residual in mm of the fit of that frame ("nan" when not measured), `evals` =
// evaluations of the residuals spent on the frame (0 when not fitted). docs/notes-fit.md.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "tracker/model/camera.h"

namespace plavis::tracker {

/// One frame of a trajectory.
struct TrajectoryFrame {
  double time_s = 0;      ///< time of the frame from the start of the recording, seconds
  int frame = 0;          ///< frame index (time_s ≈ frame / fps)
  Eigen::VectorXd alpha;  ///< model parameters, one per Trajectory::parameters, in σ
  RigidMotion pose;       ///< X_world = R(r) X_skull + t (r in radians in memory)
  double cost = 0;        ///< RMS residual (mm) of the fit; NaN when not measured
  int evals = 0;          ///< residual evaluations spent on this frame; 0 when not fitted
};

/// A trajectory: strictly increasing times, every frame with one value per parameter.
struct Trajectory {
  std::vector<std::string> parameters;
  std::vector<TrajectoryFrame> frames;

  /// The constant frame rate (Hz) of the timestamps: (n − 1) / (t_last − t_first), checked
  /// against every interval (each within 1e-6 of a period of 1/rate). Throws InputError with
  /// fewer than two frames or when the intervals are not constant (naming the frame).
  double FrameRate() const;
};

/// Reads a trajectory TSV (header first; blank lines and lines starting with '#' skipped).
/// When `expected_parameters` is not empty, the parameter columns must be exactly those.
/// Throws InputError naming the file, line and column of: an unknown or missing header
/// column, a wrong number of fields, a value that is not a finite number (cost may be "nan"),
/// a frame or evals that is not an integer (evals ≥ 0), a time that does not increase.
Trajectory ReadTrajectory(const std::filesystem::path& path,
                          const std::vector<std::string>& expected_parameters = {});

/// Writes a trajectory TSV atomically (numbers in the shortest form that reads back exactly,
/// except r which goes through degrees). Throws InputError for a frame whose α does not have
/// one value per parameter, or an unwritable destination.
void WriteTrajectory(const Trajectory& trajectory, const std::filesystem::path& path);

}  // namespace plavis::tracker
