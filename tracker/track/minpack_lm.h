#pragma once
// The tracker's second optimiser: Levenberg-Marquardt on a residual vector r(x) with
// ½‖r(x)‖² the objective, by Eigen's port of MINPACK's lmder (unsupported/Eigen/
// LevenbergMarquardt: Moré's trust-region variant, QR with column pivoting, the scaling D from
// the Jacobian's column norms), the Jacobian by forward differences with one absolute step per
// coordinate. Named MinpackLm apart from tracker/build's own small Levenberg-Marquardt
// (calibration, rigid fits): the study compares Nelder-Mead with a reference implementation. The
// thesis mentions it (section 3.4, footnote 29: the least-squares form ‖r(p)‖²₂) and kept
// Nelder-Mead; docs/TRACKING.md ("The optimiser study") compares the two.
//
// Evaluations are counted as Nelder-Mead's: one residual vector = one, and the finite-
// difference Jacobian spends n of them (n = the dimension). The budget is never exceeded: a
// Jacobian that would not fit in what remains is not started, a trial step that would exceed
// it is not evaluated; the last accepted point (the lowest ‖r‖² of the accepted steps) is
// returned.

#include <Eigen/Core>
#include <memory>
#include <string_view>
#include <type_traits>
#include <vector>

namespace plavis::tracker {

/// A non-owning reference to a residual function `void r(const double* x, double* out)` (x has
/// the solver's dimension, out the solver's residual count): a lambda or a functor, e.g.
/// `[&](const double* p, double* r) { cost.Residuals(p, r); }`. No allocation, no copy of the
/// callable, which must outlive the call it is passed to. A point with a non-finite residual is
/// never accepted.
class ResidualFunctionRef {
 public:
  template <typename F, typename = std::enable_if_t<
                            !std::is_same_v<std::remove_cvref_t<F>, ResidualFunctionRef> &&
                            !std::is_function_v<std::remove_reference_t<F>>>>
  ResidualFunctionRef(F&& f)  // NOLINT(google-explicit-constructor): passed as an argument
      : call_([](const Target& target, const double* x, double* out) {
          (*static_cast<std::remove_reference_t<F>*>(target.object))(x, out);
        }) {
    target_.object = const_cast<void*>(static_cast<const void*>(std::addressof(f)));
  }
  ResidualFunctionRef(void (*f)(const double*, double*))  // NOLINT(google-explicit-constructor)
      : call_([](const Target& target, const double* x, double* out) { target.function(x, out); }) {
    target_.function = f;
  }
  void operator()(const double* x, double* out) const { call_(target_, x, out); }

 private:
  union Target {
    void* object;
    void (*function)(const double*, double*);
  };
  Target target_{};
  void (*call_)(const Target&, const double*, double*);
};

/// Settings of the method; the defaults are the project's (docs/TRACKING.md, "The optimiser
/// study"), MINPACK's where it has one.
struct MinpackLmOptions {
  /// MINPACK's ftol: stop when a step's actual and predicted relative reductions of ‖r‖² are
  /// both ≤ ftol. 1e-4 of ‖r‖² = ε² is about 5e-5 of ε: Nelder-Mead's δa = 1e-4 on the spread of
  /// ε over the simplex.
  double ftol = 1e-4;
  /// MINPACK's xtol: stop when the trust region's radius is ≤ xtol ‖D x‖ (D the scaling).
  double xtol = 1e-6;
  /// MINPACK's gtol: stop when the cosine between r and every column of the Jacobian is ≤ gtol
  /// (0 = off, MINPACK's default).
  double gtol = 0;
  /// MINPACK's factor: the initial trust region's radius is factor ‖D x₀‖ (MINPACK: 100).
  double initial_step_bound = 100;
  /// Evaluations at most, the Jacobian's included (Nelder-Mead's N).
  int max_evaluations = 1000;
  /// The forward-difference step of each coordinate (absolute, in x's units): ∂r/∂x_j ≈
  /// (r(x + h_j e_j) − r(x)) / h_j. Empty: difference_step for every coordinate. For the
  /// tracker's p = (α, t, r) use TrackingDifferenceSteps (below). Absolute, not
  /// relative to |x_j| as Eigen's NumericalDiff: the tracker's tz is some 600 mm (a relative
  /// step of √ε_machine would move the points by 1e-5 mm, below the float descriptors'
  /// resolution) and α starts at 0.
  std::vector<double> difference_steps;
  double difference_step = 1e-3;

  /// Throws core::InputError naming the option and what is expected: ftol, xtol, gtol finite
  /// and ≥ 0, initial_step_bound > 0, max_evaluations ≥ dimension + 2 (the start, one Jacobian,
  /// one step), difference_steps empty or of size `dimension`, every step finite and ≠ 0.
  void Check(int dimension) const;
};

/// The tracker's forward-difference steps for p = (α, t, r) (eq. 1.12), the project's choice:
/// 0.01 σ per articulatory parameter, 0.02 mm per translation, 0.02° per rotation (radians in
/// p). Each moves the face's points by some 0.01-0.05 mm, 0.02-0.1 px in the tracking camera:
/// far above the float descriptors' resolution, and below the scale (σ0 of the filters, a few
/// pixels) over which the residual bends.
struct TrackingDifferenceSteps {
  double alpha_sigma = 0.01;
  double translation_mm = 0.02;
  double rotation_deg = 0.02;
  /// `alpha_count` α steps, then, with the pose, tx ty tz and rx ry rz (radians).
  std::vector<double> Steps(int alpha_count, bool with_pose) const;
};

enum class MinpackLmStop {
  kConverged,       ///< one of MINPACK's tests (ftol, xtol, gtol or machine precision) held
  kMaxEvaluations,  ///< the next Jacobian or step did not fit in the budget
  kNotFinite,       ///< the residuals at the start are not finite: nothing to minimise
};
/// "converged", "max_evaluations" or "not_finite".
std::string_view MinpackLmStopName(MinpackLmStop stop);

struct MinpackLmResult {
  Eigen::VectorXd x;        ///< the last accepted point (every accepted step lowers ‖r‖²)
  double squared_norm = 0;  ///< ‖r(x)‖²
  int evaluations = 0;      ///< residual vectors computed, the Jacobian's included
  int jacobians = 0;        ///< finite-difference Jacobians (n evaluations each)
  int iterations = 0;       ///< accepted steps
  MinpackLmStop stop = MinpackLmStop::kConverged;
  int minpack_status = 0;  ///< Eigen's LevenbergMarquardtSpace::Status, for diagnosis
};

/// The solver for a dimension n and a residual count m ≥ n; Minimize may be called any number
/// of times (once per frame). Its buffers are sized once. Not thread-safe.
class MinpackLm {
 public:
  /// Throws core::InputError for n < 1, m < n or bad options.
  MinpackLm(int dimension, int residual_count, MinpackLmOptions options = {});
  ~MinpackLm();
  MinpackLm(const MinpackLm&) = delete;
  MinpackLm& operator=(const MinpackLm&) = delete;

  /// Minimises ½‖r(x)‖² from `start` (size n).
  MinpackLmResult Minimize(ResidualFunctionRef residuals,
                           const Eigen::Ref<const Eigen::VectorXd>& start);

  int dimension() const { return n_; }
  int residual_count() const { return m_; }
  const MinpackLmOptions& options() const { return options_; }

 private:
  struct Functor;
  int n_, m_;
  MinpackLmOptions options_;
  std::vector<double> steps_;
  std::unique_ptr<Functor> functor_;
};

}  // namespace plavis::tracker
