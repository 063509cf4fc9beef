#pragma once
// The guided factor analysis of the thesis, section 1.5: seven articulatory parameters
// extracted one after the other, each the first principal component of a chosen subset of
// coordinates, with its displacement vector from a linear regression of (nearly) all the data.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tracker/model/shape_model.h"

namespace plavis::tracker {

/// Which coordinates one step's PCA uses and which points its regression leaves out.
struct GuidedStep {
  std::string parameter;                 ///< "jaw1", ...
  std::vector<std::string> pca_groups;   ///< points in any of these groups ...
  std::string pca_axes;                  ///< ... and these coordinates: "y", "z" or "xyz"
  std::vector<std::string> excluded_groups;  ///< points left out of the regression (mode = 0)
  /// Sign convention: the factor is oriented so that the mean of this coordinate over the
  /// points of `sign_group` increases with the parameter ("y", "-y", "z", ...).
  std::string sign_group;
  std::string sign_axis;
};

/// The seven steps of SPEC.md 1 / thesis 1.5 (jaw1 … lar1) with the project's sign conventions:
/// jaw1 + = jaw lowered (LT down), lips1 + = lips rounded and protruded (lip z forward),
/// lips2 + = lower lip up, lips3 + = upper lip up, lips4 + = lip corners up (smile),
/// jaw2 + = jaw forward (LT z forward), lar1 + = larynx up (throat y up).
std::vector<GuidedStep> ThesisSteps();

struct GuidedPcaResult {
  ShapeModel model;                      ///< X0 = mean posture, modes in mm per σ
  Eigen::MatrixXd factors;               ///< visemes × parameters, each column of unit SD
  std::vector<double> variance_explained_percent;  ///< per parameter, of the total variance
  double cumulative_percent = 0;
  Eigen::MatrixXd residual;              ///< visemes × 3N, data − model
};

/// Runs the steps on `data` (visemes × 3N, coordinates x1 y1 z1 x2 … in the skull frame).
/// Throws InputError when a step's PCA group has no point, naming the step and group, or when
/// data has NaN (naming the viseme row and point).
GuidedPcaResult RunGuidedPca(const Eigen::MatrixXd& data, const std::vector<ModelPoint>& points,
                             const std::vector<GuidedStep>& steps = ThesisSteps());

}  // namespace plavis::tracker
