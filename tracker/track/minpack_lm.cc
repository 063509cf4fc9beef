#include "tracker/track/minpack_lm.h"

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

namespace {

bool AllFinite(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

void MinpackLmOptions::Check(int dimension) const {
  const auto tolerance = [](double v, const char* name) {
    if (!std::isfinite(v) || v < 0)
      throw core::InputError(core::Format(
          "Levenberg-Marquardt option '%s': expected a finite value ≥ 0, got %g", name, v));
  };
  tolerance(ftol, "ftol");
  tolerance(xtol, "xtol");
  tolerance(gtol, "gtol");
  if (!std::isfinite(initial_step_bound) || !(initial_step_bound > 0))
    throw core::InputError(core::Format(
        "Levenberg-Marquardt option 'initial_step_bound': expected a finite value > 0, got %g",
        initial_step_bound));
  if (max_evaluations < dimension + 2)
    throw core::InputError(
        core::Format("Levenberg-Marquardt option 'max_evaluations': expected ≥ %d (the start, one "
                     "finite-difference Jacobian of %d evaluations and one step), got %d",
                     dimension + 2, dimension, max_evaluations));
  if (!difference_steps.empty() && static_cast<int>(difference_steps.size()) != dimension)
    throw core::InputError(core::Format(
        "Levenberg-Marquardt option 'difference_steps': expected %d steps (one per coordinate), "
        "got %zu",
        dimension, difference_steps.size()));
  const auto step = [](double h) {
    if (!std::isfinite(h) || h == 0)
      throw core::InputError(core::Format(
          "Levenberg-Marquardt option 'difference_steps': expected finite steps ≠ 0, got %g", h));
  };
  for (double h : difference_steps) step(h);
  if (difference_steps.empty()) step(difference_step);
}

std::vector<double> TrackingDifferenceSteps::Steps(int alpha_count, bool with_pose) const {
  std::vector<double> steps(static_cast<std::size_t>(alpha_count), alpha_sigma);
  if (with_pose) {
    for (int i = 0; i < 3; ++i) steps.push_back(translation_mm);
    for (int i = 0; i < 3; ++i) steps.push_back(rotation_deg * M_PI / 180);
  }
  return steps;
}

std::string_view MinpackLmStopName(MinpackLmStop stop) {
  switch (stop) {
    case MinpackLmStop::kConverged:
      return "converged";
    case MinpackLmStop::kMaxEvaluations:
      return "max_evaluations";
    case MinpackLmStop::kNotFinite:
      return "not_finite";
  }
  return "converged";
}

/// Eigen's functor: the residuals through the caller's reference, the Jacobian by forward
/// differences, every evaluation counted against the budget (a refused one returns −1, which
/// Eigen's solver reports as UserAsked, leaving x at its last accepted point).
struct MinpackLm::Functor : Eigen::DenseFunctor<double> {
  Functor(int n, int m, const std::vector<double>& steps, int budget)
      : Eigen::DenseFunctor<double>(n, m), steps(steps), budget(budget), ahead(m), trial(n) {}

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& r) {
    if (evaluations >= budget) {
      out_of_budget = true;
      return -1;
    }
    Evaluate(x, r);
    // A point whose residuals are not finite (a selected point behind the camera, a penalty
    // that overflows) is never accepted: +∞ makes the step's actual reduction negative.
    if (!AllFinite(r)) r.setConstant(std::numeric_limits<double>::infinity());
    return 0;
  }

  /// Forward differences at x, whose residuals r(x) the solver holds (fvec of its last
  /// accepted point, kept in `at` by the caller); a coordinate whose forward point is not
  /// finite takes the backward difference, and a zero column if that is not finite either.
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jacobian) {
    const int n = static_cast<int>(x.size());
    if (evaluations + n > budget) {
      out_of_budget = true;
      return -1;
    }
    const int before = evaluations;
    for (int j = 0; j < n; ++j) {
      trial = x;
      double h = steps[static_cast<std::size_t>(j)];
      trial[j] += h;
      Evaluate(trial, ahead);
      if (!AllFinite(ahead)) {
        h = -h;
        trial[j] = x[j] + h;
        if (evaluations >= budget) {
          out_of_budget = true;
          return -1;
        }
        Evaluate(trial, ahead);
      }
      if (AllFinite(ahead))
        jacobian.col(j) = (ahead - *at) / h;
      else
        jacobian.col(j).setZero();
    }
    ++jacobians;
    return evaluations - before;
  }

  void Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r) {
    (*residuals)(x.data(), r.data());
    ++evaluations;
  }

  const std::vector<double>& steps;
  int budget;
  std::optional<ResidualFunctionRef> residuals;
  const Eigen::VectorXd* at = nullptr;  // r at the point whose Jacobian is asked
  Eigen::VectorXd ahead, trial;
  int evaluations = 0;
  int jacobians = 0;
  bool out_of_budget = false;
};

MinpackLm::MinpackLm(int dimension, int residual_count, MinpackLmOptions options)
    : n_(dimension), m_(residual_count), options_(std::move(options)) {
  if (n_ < 1)
    throw core::InputError(core::Format("Levenberg-Marquardt: dimension %d, expected ≥ 1", n_));
  if (m_ < n_)
    throw core::InputError(core::Format(
        "Levenberg-Marquardt: %d residuals for %d unknowns, expected at least as many", m_, n_));
  options_.Check(n_);
  steps_ = options_.difference_steps.empty()
               ? std::vector<double>(static_cast<std::size_t>(n_), options_.difference_step)
               : options_.difference_steps;
  functor_ = std::make_unique<Functor>(n_, m_, steps_, options_.max_evaluations);
}

MinpackLm::~MinpackLm() = default;

MinpackLmResult MinpackLm::Minimize(ResidualFunctionRef residuals,
                                    const Eigen::Ref<const Eigen::VectorXd>& start) {
  if (start.size() != n_)
    throw core::Error(
        core::Format("Levenberg-Marquardt: start of size %td, expected %d", start.size(), n_));
  Functor& f = *functor_;
  f.residuals.emplace(residuals);
  f.evaluations = 0;
  f.jacobians = 0;
  f.out_of_budget = false;
  Eigen::LevenbergMarquardt<Functor> lm(f);
  lm.setFtol(options_.ftol);
  lm.setXtol(options_.xtol);
  lm.setGtol(options_.gtol);
  lm.setFactor(options_.initial_step_bound);
  lm.setMaxfev(options_.max_evaluations);

  MinpackLmResult result;
  result.x = start;
  Eigen::LevenbergMarquardtSpace::Status status = lm.minimizeInit(result.x);
  f.at = &lm.fvec();  // the solver's residuals at its current point, read by df
  if (!AllFinite(lm.fvec())) {
    result.squared_norm = std::numeric_limits<double>::infinity();
    result.evaluations = f.evaluations;
    result.stop = MinpackLmStop::kNotFinite;
    return result;
  }
  if (status == Eigen::LevenbergMarquardtSpace::NotStarted) {
    do {
      status = lm.minimizeOneStep(result.x);
    } while (status == Eigen::LevenbergMarquardtSpace::Running);
  }
  result.squared_norm = lm.fnorm() * lm.fnorm();
  result.evaluations = f.evaluations;
  result.jacobians = f.jacobians;
  result.iterations = static_cast<int>(lm.iterations()) - 1;
  result.minpack_status = static_cast<int>(status);
  result.stop =
      (f.out_of_budget || status == Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation)
          ? MinpackLmStop::kMaxEvaluations
          : MinpackLmStop::kConverged;
  f.residuals.reset();
  return result;
}

}  // namespace plavis::tracker
