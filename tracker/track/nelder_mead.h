#pragma once
// The Nelder-Mead simplex method exactly as Lagarias, Reeds, Wright & Wright (1998) state it
// and as the thesis uses it (section 3.4.1): the optimiser of the tracker's cost
// ε(p) (eq. 3.9). Allocation-free per iteration: the simplex and the trial points live in the
// solver object, which can be reused from frame to frame.

#include <Eigen/Core>
#include <memory>
#include <string_view>
#include <type_traits>
#include <vector>

namespace plavis::tracker {

/// A non-owning reference to a cost `double f(const double* x)` (x has the solver's dimension):
/// a lambda, a functor or a function. No allocation, no copy of the callable; the callable must
/// outlive the call it is passed to. A NaN cost counts as +∞ (the point is never accepted).
class CostFunctionRef {
 public:
  template <typename F,
            typename = std::enable_if_t<!std::is_same_v<std::remove_cvref_t<F>, CostFunctionRef> &&
                                        !std::is_function_v<std::remove_reference_t<F>>>>
  CostFunctionRef(F&& f)  // NOLINT(google-explicit-constructor): passed as an argument
      : call_([](const Target& target, const double* x) -> double {
          return (*static_cast<std::remove_reference_t<F>*>(target.object))(x);
        }) {
    target_.object = const_cast<void*>(static_cast<const void*>(std::addressof(f)));
  }
  CostFunctionRef(double (*f)(const double*))  // NOLINT(google-explicit-constructor)
      : call_([](const Target& target, const double* x) { return target.function(x); }) {
    target_.function = f;
  }
  double operator()(const double* x) const { return call_(target_, x); }

 private:
  union Target {
    void* object;
    double (*function)(const double*);
  };
  Target target_{};
  double (*call_)(const Target&, const double*);
};

/// Settings of the method; defaults are the thesis's (section 3.4.1).
struct NelderMeadOptions {
  /// Coefficients of Lagarias et al. (1998), thesis 3.4.1, eq. 3.11-3.14: reflection ρ,
  /// expansion χ, contraction γ (outside and inside), shrink σ, with ρ > 0, χ > 1, χ > ρ,
  /// 0 < γ < 1, 0 < σ < 1. The classical values, which the thesis used.
  double reflection = 1.0;
  double expansion = 2.0;
  double contraction = 0.5;
  double shrink = 0.5;

  /// Stopping rules, tested after the ordering step; the method stops when all three hold
  /// (thesis 3.4.1, whose names "absolute" / "relative" are swapped: docs/TRACKING.md, "The
  /// search"):
  ///   δa: (ε_{n+1} − ε_1) / (|ε_{n+1}| + |ε_1|) ≤ delta_a  (the thesis writes ε_{n+1} + ε_1;
  ///       the same for the tracker's non-negative costs; 0/0 counts as 0);
  ///   δr: ε_{n+1} − ε_1 ≤ delta_r  (1.0 "is then always true" for the thesis's costs);
  ///   δd: (1/n) ‖x_{n+1} − x_1‖₂ ≤ delta_d.
  /// +∞ disables a rule. The method also stops when the evaluations reach max_evaluations (N).
  double delta_a = 1e-4;
  double delta_r = 1.0;
  double delta_d = 0.05;
  int max_evaluations = 1000;

  /// The initial simplex (the thesis does not give it): x_1 = the start, x_{i+1} = the start
  /// + initial_steps[i] along coordinate i. Empty: default_step for every coordinate. For the
  /// tracker's parameters p = (α, t, r) use TrackingSimplexSteps (below).
  std::vector<double> initial_steps;
  double default_step = 0.5;

  /// Throws core::InputError naming the option and what is expected: the coefficient
  /// inequalities above, tolerances ≥ 0 (not NaN), max_evaluations ≥ dimension + 1 (the
  /// initial simplex), initial_steps empty or of size `dimension`, every step finite and ≠ 0.
  void Check(int dimension) const;
};

/// The tracker's initial simplex steps for p = (α, t, r) (eq. 1.12), the project's choice:
/// 0.5 σ per articulatory parameter (a frame-to-frame jaw movement at 50 Hz is up to about
/// 0.7 σ; the search starts from the previous frame), 1 mm per translation, 1° per rotation
/// (in radians, the unit of p in memory).
struct TrackingSimplexSteps {
  double alpha_sigma = 0.5;
  double translation_mm = 1.0;
  double rotation_deg = 1.0;
  /// `alpha_count` α steps, then, with the pose, tx ty tz and rx ry rz (radians).
  std::vector<double> Steps(int alpha_count, bool with_pose) const;
};

enum class NelderMeadStop {
  kConverged,       ///< the three tolerances held after an ordering step
  kMaxEvaluations,  ///< the evaluations reached max_evaluations
};
/// "converged" or "max_evaluations".
std::string_view NelderMeadStopName(NelderMeadStop stop);

/// What a minimisation found and how.
struct NelderMeadResult {
  Eigen::VectorXd x;  ///< the best point found
  double f = 0;       ///< its cost
  int evaluations = 0;
  int iterations = 0;  ///< completed iterations (steps 3-6)
  NelderMeadStop stop = NelderMeadStop::kConverged;
  // How each completed iteration ended.
  int reflections = 0;
  int expansions = 0;
  int outside_contractions = 0;
  int inside_contractions = 0;
  int shrinks = 0;
};

/// The solver for one dimension n; Minimize may be called any number of times (a tracker calls
/// it once per frame). Not thread-safe: one solver per thread.
class NelderMead {
 public:
  /// Throws core::InputError for n < 1 or bad options (NelderMeadOptions::Check).
  explicit NelderMead(int dimension, NelderMeadOptions options = {});

  /// Minimises `cost` from `start` (size n). One iteration (Lagarias et al. 1998):
  ///  1. order the vertices, ε(x_1) ≤ … ≤ ε(x_{n+1}); 2. stop if the rules above say so;
  ///  3. reflect x_r = x̄ + ρ(x̄ − x_{n+1}), x̄ the centroid of the n best; accept if
  ///     ε_1 ≤ ε_r < ε_n;  4. if ε_r < ε_1 expand x_e = x̄ + χ(x_r − x̄), accept x_e if
  ///     ε_e < ε_r, else x_r;  5. if ε_n ≤ ε_r < ε_{n+1} contract outside x_c = x̄ + γ(x_r − x̄),
  ///     accept if ε_c ≤ ε_r; if ε_r ≥ ε_{n+1} contract inside x_cc = x̄ − γ(x̄ − x_{n+1}),
  ///     accept if ε_cc < ε_{n+1} (the thesis prints "ε_r ≤ ε_{n+1}" here, a typo for ≥);
  ///  6. otherwise shrink towards x_1: v_i = x_1 + σ(x_i − x_1), i = 2 … n+1.
  /// Lagarias's tie-breaking: an accepted point v takes the position after every kept vertex
  /// with ε ≤ ε(v) (position j+1, j = min{ℓ : ε(v) < ε(x_{ℓ+1})}), the others keep their
  /// order; after a shrink x_1 stays first when a new vertex ties it; other ties keep the
  /// vertices' previous order (the initial vertices: their index order).
  /// The evaluation count never exceeds max_evaluations: when the budget runs out inside an
  /// iteration, that iteration is abandoned and the best point evaluated is returned.
  NelderMeadResult Minimize(CostFunctionRef cost, const Eigen::Ref<const Eigen::VectorXd>& start);

  int dimension() const { return n_; }
  const NelderMeadOptions& options() const { return options_; }

 private:
  bool Evaluate(CostFunctionRef cost, const Eigen::VectorXd& x, double* f);
  /// Steps 3-6 of one iteration on the ordered simplex; false when the budget ran out in it.
  bool Iterate(CostFunctionRef cost, NelderMeadResult& result);
  void SortInitial();
  void InsertAccepted(int slot);
  void ShrinkAndSort(CostFunctionRef cost);
  bool Converged() const;
  void Centroid();

  int n_;
  NelderMeadOptions options_;
  std::vector<double> steps_;
  Eigen::MatrixXd vertices_;  // n × (n+1): column = one vertex (slot)
  Eigen::VectorXd values_;    // ε per slot
  std::vector<int> order_;    // slots, best first
  Eigen::VectorXd centroid_, reflected_, trial_;
  int evaluations_ = 0;
  bool out_of_budget_ = false;
  bool pending_reflection_ = false;  // an expansion abandoned after an improving reflection
  double pending_f_ = 0;
};

}  // namespace plavis::tracker
