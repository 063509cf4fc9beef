#include "tracker/build/guided_pca.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/text.h"
#include "tracker/model/point_groups.h"

namespace plavis::tracker {
namespace {

constexpr const char* kAxisNames[3] = {"x", "y", "z"};

// Below this fraction of the data's total sum of squares, a step's PCA coordinates are taken to
// hold no variance at all (rounding noise): the factor would have no standard deviation to
// normalise by.
constexpr double kNoVarianceFraction = 1e-20;

bool InAnyGroup(const ModelPoint& point, const std::vector<std::string>& groups) {
  return std::any_of(groups.begin(), groups.end(),
                     [&](const std::string& g) { return point.InGroup(g); });
}

/// A step resolved against the points: coordinate indices into the 3N vector.
struct ResolvedStep {
  std::vector<Eigen::Index> pca;   ///< the PCA's coordinates
  std::vector<bool> regressed;     ///< per coordinate: not in an excluded group
  std::vector<Eigen::Index> sign;  ///< the sign coordinates
  double sign_direction = 1;       ///< −1 for "-y" and the like
};

[[noreturn]] void StepError(const GuidedStep& step, const std::string& what) {
  throw core::InputError("guided PCA step '" + step.parameter + "': " + what);
}

ResolvedStep Resolve(const GuidedStep& step, const std::vector<ModelPoint>& points) {
  ResolvedStep r;
  // Axes: a non-empty set of distinct letters among x, y, z.
  std::vector<int> axes;
  for (const char c : step.pca_axes) {
    const int a = c - 'x';
    if (a < 0 || a > 2 || std::find(axes.begin(), axes.end(), a) != axes.end()) {
      StepError(step, "PCA axes '" + step.pca_axes + "' must be distinct letters among x, y, z");
    }
    axes.push_back(a);
  }
  if (axes.empty()) StepError(step, "no PCA axes (expected \"y\", \"z\", \"xyz\", ...)");
  std::sort(axes.begin(), axes.end());
  if (step.pca_groups.empty()) StepError(step, "no PCA group");
  for (const auto& g : step.pca_groups) {
    const bool any = std::any_of(points.begin(), points.end(),
                                 [&](const ModelPoint& p) { return p.InGroup(g); });
    if (!any) StepError(step, "no point in PCA group '" + g + "'");
  }
  r.regressed.assign(3 * points.size(), true);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto base = static_cast<Eigen::Index>(3 * i);
    if (InAnyGroup(points[i], step.pca_groups)) {
      for (int a : axes) r.pca.push_back(base + a);
    }
    if (InAnyGroup(points[i], step.excluded_groups)) {
      for (int a = 0; a < 3; ++a) r.regressed[base + a] = false;
    }
  }
  // Sign: "[+|-]axis" over the points of sign_group that the regression keeps.
  std::string axis = step.sign_axis;
  if (!axis.empty() && (axis[0] == '-' || axis[0] == '+')) {
    r.sign_direction = axis[0] == '-' ? -1 : 1;
    axis.erase(0, 1);
  }
  if (axis.size() != 1 || axis[0] < 'x' || axis[0] > 'z') {
    StepError(step, "sign axis '" + step.sign_axis + "' must be x, y or z, optionally signed");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(3 * i) + (axis[0] - 'x');
    if (points[i].InGroup(step.sign_group) && r.regressed[c]) r.sign.push_back(c);
  }
  if (r.sign.empty()) {
    StepError(step, "sign group '" + step.sign_group +
                        "' has no point outside the excluded groups, so the sign is undefined");
  }
  return r;
}

}  // namespace

std::vector<GuidedStep> ThesisSteps() {
  namespace g = groups;
  const std::string jaw(g::kJawLine), lt(g::kLowerIncisors), lips(g::kLips), around(g::kAroundLips),
      lower(g::kLowerLip), around_lower(g::kAroundLowerLip), upper(g::kUpperLip),
      around_upper(g::kAroundUpperLip), throat(g::kThroat), corners(g::kLipCorners);
  return {
      {"jaw1", {jaw, lt}, "y", {}, lt, "-y"},
      {"lips1", {lips, around}, "xyz", {lt}, lips, "z"},
      {"lips2", {lower, around_lower}, "y", {lt}, lower, "y"},
      {"lips3", {upper, around_upper}, "y", {lt}, upper, "y"},
      {"lips4", {lips, around}, "y", {lt}, corners, "y"},
      {"jaw2", {jaw, lt}, "z", {}, lt, "z"},
      {"lar1", {throat}, "xyz", {lips, lt}, throat, "y"},
  };
}

namespace {

/// The data (visemes × 3 per point, finite) and the steps checked; the steps resolved against
/// the points.
std::vector<ResolvedStep> CheckedSteps(const Eigen::MatrixXd& data,
                                       const std::vector<ModelPoint>& points,
                                       const std::vector<GuidedStep>& steps) {
  const Eigen::Index visemes = data.rows();
  const auto n3 = static_cast<Eigen::Index>(3 * points.size());
  if (points.empty()) throw core::InputError("guided PCA: no points");
  if (data.cols() != n3) {
    throw core::InputError(core::Format(
        "guided PCA: the data have %ld columns for %zu points (3 per point: x1 y1 z1 x2 ...)",
        static_cast<long>(data.cols()), points.size()));
  }
  if (visemes < 2) {
    throw core::InputError(core::Format("guided PCA: %ld viseme(s); at least 2 are needed",
                                        static_cast<long>(visemes)));
  }
  for (Eigen::Index r = 0; r < visemes; ++r) {
    for (Eigen::Index c = 0; c < n3; ++c) {
      if (!std::isfinite(data(r, c))) {
        throw core::InputError(core::Format(
            "guided PCA: viseme row %ld (1-based), point '%s', %s: not a finite number",
            static_cast<long>(r + 1), points[c / 3].name.c_str(), kAxisNames[c % 3]));
      }
    }
  }
  if (steps.empty()) throw core::InputError("guided PCA: no steps");
  std::set<std::string> names;
  std::vector<ResolvedStep> resolved;
  for (const auto& step : steps) {
    if (step.parameter.empty()) throw core::InputError("guided PCA: a step has no parameter name");
    if (!names.insert(step.parameter).second) StepError(step, "parameter name given twice");
    resolved.push_back(Resolve(step, points));
  }
  return resolved;
}

/// One parameter: its factor f (unit standard deviation) and its mode m.
struct StepFactor {
  Eigen::VectorXd f, m;
};

/// Steps (a) and (b) of one parameter on the current residual, the factor scaled and oriented.
StepFactor ExtractFactor(const Eigen::MatrixXd& residual, const GuidedStep& step,
                         const ResolvedStep& r, double total) {
  const Eigen::Index visemes = residual.rows(), n3 = residual.cols();
  // (a) PCA of the step's coordinates of the current residual: the first component's scores.
  // The residual stays column-centred (the mean was removed and every factor has zero mean),
  // so the SVD of the raw block is the PCA.
  Eigen::MatrixXd block(visemes, static_cast<Eigen::Index>(r.pca.size()));
  for (std::size_t j = 0; j < r.pca.size(); ++j) {
    block.col(static_cast<Eigen::Index>(j)) = residual.col(r.pca[j]);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(block, Eigen::ComputeThinV);
  const double sigma = svd.singularValues()(0);
  if (!(sigma * sigma > kNoVarianceFraction * total)) {
    StepError(step, "its PCA coordinates have no variance left after the previous steps");
  }
  StepFactor out;
  Eigen::VectorXd& f = out.f;
  Eigen::VectorXd& m = out.m;
  f = block * svd.matrixV().col(0);
  // (b) Regression of every kept coordinate on f (no intercept: both are centred): m = Dᵀf / fᵀf.
  const double ff = f.squaredNorm();
  m = Eigen::VectorXd::Zero(n3);
  for (Eigen::Index c = 0; c < n3; ++c) {
    if (r.regressed[c]) m(c) = residual.col(c).dot(f) / ff;
  }
  // Unit standard deviation (n − 1) for the factor, the mode scaled so that f mᵀ is unchanged.
  const double sd = std::sqrt(ff / static_cast<double>(visemes - 1));
  f /= sd;
  m *= sd;
  // Orientation: the mean of the sign coordinates must increase with the parameter. Should it
  // be exactly zero, the largest displacement is made positive instead.
  double s = 0;
  for (Eigen::Index c : r.sign) s += m(c);
  s *= r.sign_direction;
  if (s == 0) {
    Eigen::Index largest = 0;
    m.cwiseAbs().maxCoeff(&largest);
    s = m(largest);
  }
  if (s < 0) {
    f = -f;
    m = -m;
  }
  return out;
}

}  // namespace

GuidedPcaResult RunGuidedPca(const Eigen::MatrixXd& data, const std::vector<ModelPoint>& points,
                             const std::vector<GuidedStep>& steps) {
  const std::vector<ResolvedStep> resolved = CheckedSteps(data, points, steps);
  const Eigen::Index visemes = data.rows();
  const auto n3 = static_cast<Eigen::Index>(3 * points.size());

  // Step 1 of the thesis: centre the data on the mean posture.
  const Eigen::VectorXd mean = data.colwise().mean().transpose();
  Eigen::MatrixXd residual = data.rowwise() - mean.transpose();
  const double total = residual.squaredNorm();
  if (!(total > 0))
    throw core::InputError("guided PCA: the data have no variance (all visemes equal)");

  const auto parameters = static_cast<Eigen::Index>(steps.size());
  Eigen::MatrixXd factors(visemes, parameters);
  Eigen::MatrixXd modes = Eigen::MatrixXd::Zero(n3, parameters);
  std::vector<double> explained;
  std::vector<std::string> parameter_names;
  for (Eigen::Index k = 0; k < parameters; ++k) {
    const StepFactor factor = ExtractFactor(residual, steps[k], resolved[k], total);
    // (c) Subtract the contribution.
    const double before = residual.squaredNorm();
    residual.noalias() -= factor.f * factor.m.transpose();
    explained.push_back(100 * (before - residual.squaredNorm()) / total);
    factors.col(k) = factor.f;
    modes.col(k) = factor.m;
    parameter_names.push_back(steps[k].parameter);
  }

  GuidedPcaResult result{ShapeModel(points, mean, modes, parameter_names), factors, explained, 0,
                         residual};
  result.cumulative_percent = 100 * (total - residual.squaredNorm()) / total;
  return result;
}

}  // namespace plavis::tracker
