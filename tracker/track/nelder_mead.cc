#include "tracker/track/nelder_mead.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {
namespace {

[[noreturn]] void BadOption(const char* name, const std::string& what) {
  throw core::InputError(std::string("Nelder-Mead option '") + name + "': " + what);
}

void CheckTolerance(const char* name, double value) {
  if (std::isnan(value) || value < 0) {
    BadOption(name, core::Format("expected a tolerance ≥ 0 (+inf disables it), got %g", value));
  }
}

}  // namespace

void NelderMeadOptions::Check(int dimension) const {
  if (!(reflection > 0) || !std::isfinite(reflection)) {
    BadOption("reflection", core::Format("expected ρ > 0, got %g", reflection));
  }
  if (!(expansion > 1) || !(expansion > reflection) || !std::isfinite(expansion)) {
    BadOption("expansion",
              core::Format("expected χ > 1 and χ > ρ = %g, got %g", reflection, expansion));
  }
  if (!(contraction > 0 && contraction < 1)) {
    BadOption("contraction", core::Format("expected 0 < γ < 1, got %g", contraction));
  }
  if (!(shrink > 0 && shrink < 1)) {
    BadOption("shrink", core::Format("expected 0 < σ < 1, got %g", shrink));
  }
  CheckTolerance("delta_a", delta_a);
  CheckTolerance("delta_r", delta_r);
  CheckTolerance("delta_d", delta_d);
  if (max_evaluations < dimension + 1) {
    BadOption("max_evaluations",
              core::Format("expected at least %d (the initial simplex of %d vertices), got %d",
                           dimension + 1, dimension + 1, max_evaluations));
  }
  if (!initial_steps.empty() && static_cast<int>(initial_steps.size()) != dimension) {
    BadOption("initial_steps", core::Format("expected %d steps (one per coordinate), got %zu",
                                            dimension, initial_steps.size()));
  }
  for (std::size_t i = 0; i < initial_steps.size(); ++i) {
    if (!std::isfinite(initial_steps[i]) || initial_steps[i] == 0) {
      BadOption("initial_steps", core::Format("step %zu: expected a finite non-zero step, got %g",
                                              i + 1, initial_steps[i]));
    }
  }
  if (initial_steps.empty() && (!std::isfinite(default_step) || default_step == 0)) {
    BadOption("default_step",
              core::Format("expected a finite non-zero step, got %g", default_step));
  }
}

std::vector<double> TrackingSimplexSteps::Steps(int alpha_count, bool with_pose) const {
  std::vector<double> steps(static_cast<std::size_t>(alpha_count), alpha_sigma);
  if (with_pose) {
    const double rotation_rad = rotation_deg * std::numbers::pi / 180.0;
    steps.insert(steps.end(), {translation_mm, translation_mm, translation_mm, rotation_rad,
                               rotation_rad, rotation_rad});
  }
  return steps;
}

std::string_view NelderMeadStopName(NelderMeadStop stop) {
  return stop == NelderMeadStop::kConverged ? "converged" : "max_evaluations";
}

NelderMead::NelderMead(int dimension, NelderMeadOptions options)
    : n_(dimension), options_(std::move(options)) {
  if (dimension < 1) {
    throw core::InputError(core::Format("Nelder-Mead: dimension must be ≥ 1, got %d", dimension));
  }
  options_.Check(dimension);
  steps_ = options_.initial_steps.empty()
               ? std::vector<double>(static_cast<std::size_t>(n_), options_.default_step)
               : options_.initial_steps;
  vertices_.resize(n_, n_ + 1);
  values_.resize(n_ + 1);
  order_.resize(static_cast<std::size_t>(n_) + 1);
  centroid_.resize(n_);
  reflected_.resize(n_);
  trial_.resize(n_);
}

bool NelderMead::Evaluate(CostFunctionRef cost, const Eigen::VectorXd& x, double* f) {
  if (evaluations_ >= options_.max_evaluations) {
    out_of_budget_ = true;
    return false;
  }
  const double value = cost(x.data());
  *f = std::isnan(value) ? std::numeric_limits<double>::infinity() : value;
  ++evaluations_;
  return true;
}

// Stable insertion sort of the slots by value: ties keep their current order (no allocation,
// unlike std::stable_sort; n + 1 is small).
void NelderMead::SortInitial() {
  for (int i = 1; i <= n_; ++i) {
    const int slot = order_[i];
    int j = i;
    while (j > 0 && values_[order_[j - 1]] > values_[slot]) {
      order_[j] = order_[j - 1];
      --j;
    }
    order_[j] = slot;
  }
}

// The accepted point has replaced the worst vertex in slot order_[n]; it moves to the position
// after every kept vertex whose value is ≤ its own (Lagarias et al. 1998, tie-breaking).
void NelderMead::InsertAccepted(int slot) {
  const double v = values_[slot];
  int position = 0;
  while (position < n_ && values_[order_[position]] <= v) ++position;
  for (int i = n_; i > position; --i) order_[i] = order_[i - 1];
  order_[position] = slot;
}

void NelderMead::ShrinkAndSort(CostFunctionRef cost) {
  const int best = order_[0];
  for (int i = 1; i <= n_; ++i) {
    const int slot = order_[i];
    trial_ = vertices_.col(best) + options_.shrink * (vertices_.col(slot) - vertices_.col(best));
    double f = 0;
    if (!Evaluate(cost, trial_, &f)) break;
    vertices_.col(slot) = trial_;
    values_[slot] = f;
  }
  // x_1 is first in order_, so a stable sort keeps it first when a new vertex ties it.
  SortInitial();
}

bool NelderMead::Converged() const {
  const int best = order_[0];
  const int worst = order_[n_];
  const double spread = values_[worst] - values_[best];
  const double scale = std::abs(values_[worst]) + std::abs(values_[best]);
  const double ratio = spread == 0 ? 0.0 : spread / scale;
  const double distance = (vertices_.col(worst) - vertices_.col(best)).norm() / n_;
  return ratio <= options_.delta_a && spread <= options_.delta_r && distance <= options_.delta_d;
}

void NelderMead::Centroid() {
  centroid_.setZero();
  for (int i = 0; i < n_; ++i) centroid_ += vertices_.col(order_[i]);
  centroid_ /= n_;
}

bool NelderMead::Iterate(CostFunctionRef cost, NelderMeadResult& result) {
  const double rho = options_.reflection, chi = options_.expansion;
  const double gamma = options_.contraction;
  const int worst = order_[n_];
  const double f1 = values_[order_[0]], fn = values_[order_[n_ - 1]], fw = values_[worst];
  Centroid();
  reflected_ = (1 + rho) * centroid_ - rho * vertices_.col(worst);  // eq. 3.11
  double fr = 0;
  if (!Evaluate(cost, reflected_, &fr)) return false;
  if (f1 <= fr && fr < fn) {  // step 3: accept the reflection
    vertices_.col(worst) = reflected_;
    values_[worst] = fr;
    ++result.reflections;
  } else if (fr < f1) {                                   // step 4: expansion
    trial_ = centroid_ + chi * (reflected_ - centroid_);  // eq. 3.12
    double fe = 0;
    if (!Evaluate(cost, trial_, &fe)) {
      pending_reflection_ = true;  // x_r is better than every vertex: the result
      pending_f_ = fr;
      return false;
    }
    const bool expanded = fe < fr;
    vertices_.col(worst) = expanded ? trial_ : reflected_;
    values_[worst] = expanded ? fe : fr;
    ++(expanded ? result.expansions : result.reflections);
  } else {  // step 5: contraction, outside (ε_n ≤ ε_r < ε_{n+1}) or inside (ε_r ≥ ε_{n+1})
    const bool outside = fr < fw;
    if (outside) {
      trial_ = centroid_ + gamma * (reflected_ - centroid_);  // eq. 3.13
    } else {
      trial_ = centroid_ - gamma * (centroid_ - vertices_.col(worst));  // eq. 3.14
    }
    double fc = 0;
    if (!Evaluate(cost, trial_, &fc)) return false;
    if (!(outside ? fc <= fr : fc < fw)) {  // step 6: shrink towards the best vertex
      ShrinkAndSort(cost);
      if (out_of_budget_) return false;
      ++result.shrinks;
      return true;
    }
    vertices_.col(worst) = trial_;
    values_[worst] = fc;
    ++(outside ? result.outside_contractions : result.inside_contractions);
  }
  InsertAccepted(worst);
  return true;
}

NelderMeadResult NelderMead::Minimize(CostFunctionRef cost,
                                      const Eigen::Ref<const Eigen::VectorXd>& start) {
  if (start.size() != n_) {
    throw core::InputError(core::Format("Nelder-Mead: the start has %d coordinates, expected %d",
                                        static_cast<int>(start.size()), n_));
  }
  NelderMeadResult result;
  evaluations_ = 0;
  out_of_budget_ = false;
  pending_reflection_ = false;
  // The initial simplex (max_evaluations ≥ n + 1 was checked).
  for (int j = 0; j <= n_; ++j) {
    vertices_.col(j) = start;
    if (j > 0) vertices_(j - 1, j) += steps_[static_cast<std::size_t>(j - 1)];
    trial_ = vertices_.col(j);
    Evaluate(cost, trial_, &values_[j]);
    order_[static_cast<std::size_t>(j)] = j;
  }
  SortInitial();
  // Steps 1-2 (ordering is kept by Iterate) and 3-6 until a stopping rule holds.
  result.stop = NelderMeadStop::kMaxEvaluations;
  while (true) {
    if (Converged()) {
      result.stop = NelderMeadStop::kConverged;
      break;
    }
    if (evaluations_ >= options_.max_evaluations || !Iterate(cost, result)) break;
    ++result.iterations;
  }
  result.evaluations = evaluations_;
  result.x = pending_reflection_ ? reflected_ : Eigen::VectorXd(vertices_.col(order_[0]));
  result.f = pending_reflection_ ? pending_f_ : values_[order_[0]];
  return result;
}

}  // namespace plavis::tracker
