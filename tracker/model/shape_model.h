#pragma once
// The speaker's 3D articulatory shape model (thesis section 1.5): X = X0 + M_X · α (eq. 1.11),
// immutable once built, and its folder format (docs/FORMATS.md, loadable from Python).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace plavis::tracker {

/// The thesis's seven articulatory parameters, in the order they are extracted.
inline const std::vector<std::string> kParameterNames = {"jaw1",  "lips1", "lips2", "lips3",
                                                         "lips4", "jaw2",  "lar1"};

/// A model point: a bead, a lip point, LT, ... with its group tags (tracker/model/point_groups.h).
struct ModelPoint {
  std::string name;
  std::vector<std::string> groups;
  bool InGroup(std::string_view group) const;
};

/// The immutable model. Coordinates in mm in the skull frame (origin at the lower junction of
/// the upper incisors; x to the speaker's left, y up, z out of the face). Parameters are
/// normalised by their standard deviation over the training visemes (α = ±2 means ±2σ).
class ShapeModel {
 public:
  ShapeModel(std::vector<ModelPoint> points, Eigen::VectorXd mean, Eigen::MatrixXd modes,
             std::vector<std::string> parameter_names);

  const std::vector<ModelPoint>& points() const { return points_; }
  const Eigen::VectorXd& mean() const { return mean_; }    ///< X0, 3N (x1 y1 z1 x2 ...)
  const Eigen::MatrixXd& modes() const { return modes_; }  ///< M_X, 3N × parameters
  const std::vector<std::string>& parameter_names() const { return parameter_names_; }
  int point_count() const { return static_cast<int>(points_.size()); }
  /// Index of a point by name, or -1.
  int PointIndex(std::string_view name) const;

  /// X0 + M_X · α as a 3N vector (eq. 1.11); throws InputError for a wrong size.
  Eigen::VectorXd Synthesize(const Eigen::VectorXd& alpha) const;
  /// The same as a 3 × N matrix.
  Eigen::Matrix3Xd SynthesizePoints(const Eigen::VectorXd& alpha) const;

 private:
  std::vector<ModelPoint> points_;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd modes_;
  std::vector<std::string> parameter_names_;
};

/// Writes the model folder atomically: model.json (format, units, frame, points with groups,
/// parameter names), mean.tsv (name x y z per point) and modes.tsv (one row per coordinate
/// "name.x", one column per parameter).
void SaveShapeModel(const ShapeModel& model, const std::filesystem::path& dir);
/// Reads a model folder; throws InputError naming the file and line of any inconsistency.
ShapeModel LoadShapeModel(const std::filesystem::path& dir);

}  // namespace plavis::tracker
