#include "tracker/fit/ground_truth.h"

#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {
namespace {

/// x[k] for any integer k: inside the series its sample, outside its point reflection about
/// the nearer end sample, x[−k] = 2 x[0] − x[k] and x[n−1+k] = 2 x[n−1] − x[n−1−k], applied
/// again while the index is still outside (n ≥ 2, so every reflection gets nearer).
double Reflected(const Eigen::MatrixXd& series, Eigen::Index col, Eigen::Index k) {
  const Eigen::Index n = series.rows();
  if (k < 0) return 2 * series(0, col) - Reflected(series, col, -k);
  if (k >= n) return 2 * series(n - 1, col) - Reflected(series, col, 2 * (n - 1) - k);
  return series(k, col);
}

}  // namespace

void SmoothingOptions::Check() const {
  if (half_width < 0 || half_width > 50) {
    throw core::InputError(
        core::Format("smoothing: half_width = %d, expected 0 ... 50", half_width));
  }
  inversion.Check();
}

std::vector<double> BinomialTaps(int half_width) {
  if (half_width < 0) {
    throw core::InputError(core::Format("smoothing: half_width = %d, expected >= 0", half_width));
  }
  // Row 2h of Pascal's triangle divided by its sum 4^h, built by halving and adding.
  std::vector<double> taps = {1.0};
  for (int order = 1; order <= 2 * half_width; ++order) {
    std::vector<double> next(taps.size() + 1, 0.0);
    for (std::size_t k = 0; k < taps.size(); ++k) {
      next[k] += taps[k] / 2;
      next[k + 1] += taps[k] / 2;
    }
    taps = std::move(next);
  }
  return taps;
}

Eigen::MatrixXd SmoothSeries(const Eigen::MatrixXd& series, const SmoothingOptions& options) {
  options.Check();
  const Eigen::Index n = series.rows();
  if (n < 2 || options.half_width == 0) return series;
  const std::vector<double> taps = BinomialTaps(options.half_width);
  const int h = options.half_width;
  Eigen::MatrixXd out(n, series.cols());
  for (Eigen::Index c = 0; c < series.cols(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) {
      double sum = 0;
      for (int j = -h; j <= h; ++j) sum += taps[j + h] * Reflected(series, c, i + j);
      out(i, c) = sum;
    }
  }
  return out;
}

Trajectory GroundTruthTrajectory(const ShapeModel& model,
                                 const std::vector<Eigen::Matrix3Xd>& observed_frames, double fps,
                                 const SmoothingOptions& options) {
  options.Check();
  if (observed_frames.empty()) throw core::InputError("ground truth: no frame to invert");
  if (!(fps > 0) || !std::isfinite(fps)) {
    throw core::InputError(core::Format("ground truth: fps = %g, expected > 0", fps));
  }
  const auto p = static_cast<Eigen::Index>(model.parameter_names().size());
  const auto n = static_cast<Eigen::Index>(observed_frames.size());
  // One row per frame: α, t, r (radians; small head rotations, so smoothing the angles
  // linearly is smoothing the rotation).
  Eigen::MatrixXd raw(n, p + 6);
  std::vector<int> evals(static_cast<std::size_t>(n));
  Inversion previous;
  for (Eigen::Index k = 0; k < n; ++k) {
    Inversion inv;
    try {
      inv = InvertShapeModel(model, observed_frames[k], k > 0 ? &previous : nullptr,
                             options.inversion);
    } catch (const core::InputError& e) {
      throw core::InputError(core::Format("ground truth: frame %ld: ", static_cast<long>(k)) +
                             e.what());
    }
    raw.row(k).head(p) = inv.alpha.transpose();
    raw.row(k).segment<3>(p) = inv.pose.t.transpose();
    raw.row(k).segment<3>(p + 3) = inv.pose.r.transpose();
    evals[k] = inv.evaluations;
    previous = std::move(inv);
  }
  const Eigen::MatrixXd smooth = SmoothSeries(raw, options);
  Trajectory out;
  out.parameters = model.parameter_names();
  for (Eigen::Index k = 0; k < n; ++k) {
    TrajectoryFrame f;
    f.frame = static_cast<int>(k);
    f.time_s = static_cast<double>(k) / fps;
    f.alpha = smooth.row(k).head(p).transpose();
    f.pose.t = smooth.row(k).segment<3>(p).transpose();
    f.pose.r = smooth.row(k).segment<3>(p + 3).transpose();
    f.cost = RmsResidual(model, f.alpha, f.pose, observed_frames[k]);
    f.evals = evals[k];
    out.frames.push_back(std::move(f));
  }
  return out;
}

}  // namespace plavis::tracker
