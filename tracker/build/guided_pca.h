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
  std::string parameter;                     ///< "jaw1", ...
  std::vector<std::string> pca_groups;       ///< points in any of these groups ...
  std::string pca_axes;                      ///< ... and these coordinates: "y", "z" or "xyz"
  std::vector<std::string> excluded_groups;  ///< points left out of the regression (mode = 0)
  /// Sign convention: the factor is oriented so that the mean of this coordinate over the
  /// points of `sign_group` increases with the parameter ("y", "-y", "z", ...).
  std::string sign_group;
  std::string sign_axis;
};

/// The seven steps of thesis section 1.5 (jaw1 … lar1) with the project's sign conventions:
/// jaw1 + = jaw lowered (LT down), lips1 + = lips rounded and protruded (lip z forward),
/// lips2 + = lower lip up, lips3 + = upper lip up, lips4 + = lip corners up (smile),
/// jaw2 + = jaw forward (LT z forward), lar1 + = larynx up (throat y up).
/// As (sign_group, sign_axis): (LT, -y), (lips, z), (lower_lip, y), (upper_lip, y),
/// (lip_corners, y), (LT, z), (throat, y); lips4 thus needs the two corner lip points tagged
/// "lip_corners".
std::vector<GuidedStep> ThesisSteps();

struct GuidedPcaResult {
  ShapeModel model;         ///< X0 = mean posture, modes in mm per σ
  Eigen::MatrixXd factors;  ///< visemes × parameters, each column of unit SD
  std::vector<double> variance_explained_percent;  ///< per parameter, of the total variance
  double cumulative_percent = 0;
  Eigen::MatrixXd residual;  ///< visemes × 3N, data − model
};

/// Runs the steps on `data` (visemes × 3N, coordinates x1 y1 z1 x2 … in the skull frame).
/// Thesis section 1.5: (1) centre the data on the mean posture; then for each step (a) the
/// first principal component of the step's coordinates of the current residual gives the
/// factor f (its scores), (b) the displacement vector is the regression of every coordinate of
/// the points outside `excluded_groups` on f, m = Dᵀf / fᵀf (0 for excluded points), (c) f mᵀ
/// is subtracted. Each factor is then scaled to unit sample standard deviation (n − 1) and its
/// mode by the inverse, so the model is unchanged, and oriented by the step's sign convention
/// (if the sign coordinates' mean displacement is exactly 0, the largest displacement is made
/// positive). variance_explained_percent[k] = (‖D_before‖² − ‖D_after‖²) / ‖D_centred‖² × 100;
/// residual = data − (X0 + M_X α) per viseme.
/// Throws InputError when a step's PCA group has no point, naming the step and group, when
/// data has NaN or infinity (naming the 1-based viseme row, the point and the axis), for fewer
/// than 2 visemes, a column count other than 3 × points, a malformed step (axes, sign axis, a
/// sign group with no regressed point, a repeated parameter) or a step whose PCA coordinates
/// have no variance left.
GuidedPcaResult RunGuidedPca(const Eigen::MatrixXd& data, const std::vector<ModelPoint>& points,
                             const std::vector<GuidedStep>& steps = ThesisSteps());

}  // namespace plavis::tracker
