// Tests of the Nelder-Mead method (tracker/track/nelder_mead.h): iterations traced by hand on
// small functions (which vertex is replaced by which step, with the numbers), Lagarias's
// tie-breaking, each stopping rule alone and together, the evaluation cap, Rosenbrock, the
// options' checks and the absence of allocation per iteration.
//
// This file counts allocations (Eigen allocates with malloc, operator new ends in malloc): it
// wraps glibc's malloc, calloc and realloc, forwarding to glibc's own functions (__libc_malloc,
// ...), the only such wrappers in the tracker_tests binary; under AddressSanitizer, which owns
// malloc, through the sanitizer's allocation hook instead (a wrapper would run before the
// sanitizer is initialised).

#include "tracker/track/nelder_mead.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include "core/error.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer runtime's hook (sanitizer/allocator_interface.h, which GCC 12 does not ship).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void CountAllocation(const volatile void*, std::size_t) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
void IgnoreFree(const volatile void*) {}
const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(CountAllocation, IgnoreFree);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
void* malloc(std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
}
#endif

namespace plavis::tracker {
namespace {

// Where the simplex stops in Rosenbrock's valley (delta_d = 1e-8 on the simplex's size).
constexpr double kRosenbrockX = 1e-5;
// Where the simplex stops on the 7-parameter quadratic (delta_d = 1e-7).
constexpr double kQuadraticX = 1e-4;

/// A cost that records every point it is asked about.
struct Recorder {
  std::vector<std::vector<double>> points;
  std::vector<double> values;
};

NelderMeadOptions Unstoppable(int max_evaluations) {
  NelderMeadOptions o;
  o.delta_a = o.delta_r = o.delta_d = 0;  // never converged unless the simplex collapses
  o.max_evaluations = max_evaluations;
  o.default_step = 1;
  return o;
}

void ExpectPoint(const std::vector<double>& actual, double x, double y, const char* what) {
  ASSERT_EQ(actual.size(), 2u) << what;
  EXPECT_DOUBLE_EQ(actual[0], x) << what;
  EXPECT_DOUBLE_EQ(actual[1], y) << what;
}

// f(x, y) = x² + 2y² from (1, 1) with unit steps, traced by hand (values are exact in binary):
// initial A = (1, 1) 3, B = (2, 1) 6, C = (1, 2) 9; order A B C.
//  1. x̄ = (A+B)/2 = (1.5, 1); x_r = 2x̄ − C = (2, 0), ε_r = 4: ε_1 = 3 ≤ 4 < ε_2 = 6 →
//     reflection accepted; it goes between A and B: A(3) R(4) B(6).
//  2. x̄ = (A+R)/2 = (1.5, 0.5); x_r = 2x̄ − B = (1, 0), ε_r = 1 < 3 → expansion
//     x_e = x̄ + 2(x_r − x̄) = (0.5, −0.5), ε_e = 0.75 < 1 → accepted: E(0.75) A(3) R(4).
//  3. x̄ = (E+A)/2 = (0.75, 0.25); x_r = 2x̄ − R = (−0.5, 0.5), ε_r = 0.75: ε_1 = 0.75 ≤ 0.75 <
//     ε_2 = 3 → reflection accepted; a TIE with E: Lagarias puts the new point after E:
//     E(0.75) R3(0.75) A(3).
//  4. x̄ = (E+R3)/2 = (0, 0); x_r = −A = (−1, −1), ε_r = 3 ≥ ε_3 = 3 → inside contraction
//     x_cc = x̄ − ½(x̄ − A) = (0.5, 0.5), ε = 0.75 < 3 → accepted, LAST of three equal values:
//     E R3 C4, all 0.75.
//  5. The worst is C4 (tie-breaking): x̄ = (E+R3)/2 = (0, 0); x_r = (−0.5, −0.5), ε_r = 0.75 ≥
//     ε_3 → inside x_cc = (0.25, 0.25), ε = 0.1875 → accepted first: C5 E R3.
//  6. x̄ = (C5+E)/2 = (0.375, −0.125); x_r = 2x̄ − R3 = (1.25, −0.75), ε_r = 2.6875 ≥ 0.75 →
//     inside x_cc = x̄ − ½(x̄ − R3) = (−0.0625, 0.1875), ε = 0.07421875 → accepted first.
// 3 + 1 + 2 + 1 + 2 + 2 + 2 = 13 evaluations: a cap of 13 stops right after step 6.
TEST(NelderMead, FollowsTheHandTraceOnAQuadratic) {
  Recorder rec;
  auto f = [&](const double* x) {
    rec.points.push_back({x[0], x[1]});
    const double v = x[0] * x[0] + 2 * x[1] * x[1];
    rec.values.push_back(v);
    return v;
  };
  NelderMead solver(2, Unstoppable(13));
  const NelderMeadResult r = solver.Minimize(f, Eigen::Vector2d(1, 1));
  ASSERT_EQ(rec.points.size(), 13u);
  ExpectPoint(rec.points[0], 1, 1, "A");
  ExpectPoint(rec.points[1], 2, 1, "B");
  ExpectPoint(rec.points[2], 1, 2, "C");
  ExpectPoint(rec.points[3], 2, 0, "1: reflection");
  ExpectPoint(rec.points[4], 1, 0, "2: reflection");
  ExpectPoint(rec.points[5], 0.5, -0.5, "2: expansion");
  ExpectPoint(rec.points[6], -0.5, 0.5, "3: reflection (tie)");
  ExpectPoint(rec.points[7], -1, -1, "4: reflection");
  ExpectPoint(rec.points[8], 0.5, 0.5, "4: inside contraction");
  ExpectPoint(rec.points[9], -0.5, -0.5, "5: reflection of C4, the worst of three ties");
  ExpectPoint(rec.points[10], 0.25, 0.25, "5: inside contraction");
  ExpectPoint(rec.points[11], 1.25, -0.75, "6: reflection");
  ExpectPoint(rec.points[12], -0.0625, 0.1875, "6: inside contraction");
  EXPECT_EQ(r.iterations, 6);
  EXPECT_EQ(r.reflections, 2);
  EXPECT_EQ(r.expansions, 1);
  EXPECT_EQ(r.inside_contractions, 3);
  EXPECT_EQ(r.outside_contractions, 0);
  EXPECT_EQ(r.shrinks, 0);
  EXPECT_EQ(r.evaluations, 13);
  EXPECT_EQ(r.stop, NelderMeadStop::kMaxEvaluations);
  EXPECT_DOUBLE_EQ(r.f, 0.07421875);
  EXPECT_DOUBLE_EQ(r.x[0], -0.0625);
  EXPECT_DOUBLE_EQ(r.x[1], 0.1875);
}

// f(x) = x² from 1 with a step of 2: vertices 1 (1) and 3 (9). x̄ = 1, x_r = −1, ε_r = 1: not
// < ε_n = ε_1 = 1 (n = 1), not < ε_1, but ε_n ≤ ε_r < ε_2 = 9 → outside contraction
// x_c = x̄ + ½(x_r − x̄) = 0, ε_c = 0 ≤ ε_r → accepted.
TEST(NelderMead, ContractsOutsideByHand) {
  Recorder rec;
  auto f = [&](const double* x) {
    rec.points.push_back({x[0]});
    return x[0] * x[0];
  };
  NelderMeadOptions o = Unstoppable(4);
  o.initial_steps = {2};
  NelderMead solver(1, o);
  const NelderMeadResult r = solver.Minimize(f, Eigen::VectorXd::Constant(1, 1.0));
  ASSERT_EQ(rec.points.size(), 4u);
  EXPECT_DOUBLE_EQ(rec.points[2][0], -1);
  EXPECT_DOUBLE_EQ(rec.points[3][0], 0);
  EXPECT_EQ(r.outside_contractions, 1);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_DOUBLE_EQ(r.x[0], 0);
  EXPECT_DOUBLE_EQ(r.f, 0);
}

// g(x) = x² + 16 x² (1 − x²)² (g(0) = 0, g(±1) = 1, g(±0.5) = 2.5, g(0.25) = 0.94140625),
// f(x, y) = g(x) + g(y) from (0, 0), unit steps: A = (0,0) 0, B = (1,0) 1, C = (0,1) 1 (B before
// C: index order). x̄ = (0.5, 0), x_r = 2x̄ − C = (1, −1), ε_r = 2 ≥ ε_3 = 1 → inside
// x_cc = x̄ − ½(x̄ − C) = (0.25, 0.5), ε = 0.94140625 + 2.5 ≥ 1 → shrink towards A:
// (0.5, 0) 2.5 and (0, 0.5) 2.5. Then x̄ = (0.25, 0), x_r = 2x̄ − (0, 0.5) = (0.5, −0.5), ε = 5
// ≥ 2.5 → inside x_cc = x̄ − ½(x̄ − (0, 0.5)) = (0.125, 0.25), accepted (ε < 2.5).
TEST(NelderMead, ShrinksByHandWhenTheContractionFails) {
  auto g = [](double x) { return x * x + 16 * x * x * (1 - x * x) * (1 - x * x); };
  Recorder rec;
  auto f = [&](const double* x) {
    rec.points.push_back({x[0], x[1]});
    return g(x[0]) + g(x[1]);
  };
  NelderMead solver(2, Unstoppable(9));
  const NelderMeadResult r = solver.Minimize(f, Eigen::Vector2d(0, 0));
  ASSERT_EQ(rec.points.size(), 9u);
  ExpectPoint(rec.points[3], 1, -1, "reflection");
  ExpectPoint(rec.points[4], 0.25, 0.5, "inside contraction");
  ExpectPoint(rec.points[5], 0.5, 0, "shrunk B");
  ExpectPoint(rec.points[6], 0, 0.5, "shrunk C");
  ExpectPoint(rec.points[7], 0.5, -0.5, "reflection after the shrink");
  ExpectPoint(rec.points[8], 0.125, 0.25, "inside contraction");
  EXPECT_EQ(r.shrinks, 1);
  EXPECT_EQ(r.inside_contractions, 1);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_DOUBLE_EQ(r.f, 0);
  EXPECT_DOUBLE_EQ(r.x[0], 0);
  EXPECT_DOUBLE_EQ(r.x[1], 0);
}

// f(x) = x² + c from 1 with a unit step, by hand: vertices 1, 2. Iteration 1: x_r = 0 < ε_1,
// x_e = −1 is not better → x_r accepted: {0, 1}. Every next iteration: x_r = −h (ε = ε_2) →
// inside contraction to h/2: after k ≥ 1 iterations the simplex is {0, 2^−(k−1)}, so
// ε_2 − ε_1 = 4^−(k−1), (1/n)‖x_2 − x_1‖ = 2^−(k−1), and 2 + 2k evaluations were spent.
struct OneDimensional {
  double c;
  NelderMeadResult Run(double delta_a, double delta_r, double delta_d) const {
    NelderMeadOptions o;
    o.delta_a = delta_a;
    o.delta_r = delta_r;
    o.delta_d = delta_d;
    o.default_step = 1;
    NelderMead solver(1, o);
    auto f = [this](const double* x) { return x[0] * x[0] + c; };
    return solver.Minimize(f, Eigen::VectorXd::Constant(1, 1.0));
  }
};
const double kOff = std::numeric_limits<double>::infinity();

TEST(NelderMead, StopsOnTheVertexDistanceAlone) {
  // 2^−(k−1) ≤ 0.05 first for k − 1 = 5 (0.03125; 2^−4 = 0.0625): 6 iterations, 14 evaluations.
  const NelderMeadResult r = OneDimensional{0}.Run(kOff, kOff, 0.05);
  EXPECT_EQ(r.stop, NelderMeadStop::kConverged);
  EXPECT_EQ(r.iterations, 6);
  EXPECT_EQ(r.evaluations, 14);
  EXPECT_EQ(r.x[0], 0);
}

TEST(NelderMead, StopsOnTheValueDifferenceAlone) {
  // 4^−(k−1) ≤ 1e-4 first for k − 1 = 7 (6.1e-5; 4^−6 = 2.4e-4): 8 iterations, 18 evaluations.
  const NelderMeadResult r = OneDimensional{0}.Run(kOff, 1e-4, kOff);
  EXPECT_EQ(r.stop, NelderMeadStop::kConverged);
  EXPECT_EQ(r.iterations, 8);
  EXPECT_EQ(r.evaluations, 18);
}

TEST(NelderMead, StopsOnTheValueRatioAlone) {
  // c = 1: 4^−m / (2 + 4^−m) ≤ 1e-5 first for m = 8 (7.6e-6; m = 7: 3.05e-5): 9 iterations.
  const NelderMeadResult r = OneDimensional{1}.Run(1e-5, kOff, kOff);
  EXPECT_EQ(r.stop, NelderMeadStop::kConverged);
  EXPECT_EQ(r.iterations, 9);
  EXPECT_EQ(r.evaluations, 20);
  EXPECT_DOUBLE_EQ(r.f, 1);
}

TEST(NelderMead, NeedsAllThreeRulesWithTheThesisDefaults) {
  // c = 1, δa = 1e-4 (m = 7: 3.05e-5 ≤ 1e-4; m = 6: 1.2e-4 no), δr = 1 (always), δd = 0.05
  // (m = 5): all three from m = 7, i.e. 8 iterations — not 6, when δd alone holds.
  const NelderMeadOptions defaults;
  const NelderMeadResult r =
      OneDimensional{1}.Run(defaults.delta_a, defaults.delta_r, defaults.delta_d);
  EXPECT_EQ(r.stop, NelderMeadStop::kConverged);
  EXPECT_EQ(r.iterations, 8);
  EXPECT_EQ(r.evaluations, 18);
}

double Rosenbrock(const double* x) {
  return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
}

TEST(NelderMead, MinimisesRosenbrockToATolerance) {
  NelderMeadOptions o;
  o.delta_a = kOff;
  o.delta_r = 1e-14;
  o.delta_d = 1e-8;
  o.max_evaluations = 5000;
  NelderMead solver(2, o);
  const NelderMeadResult r = solver.Minimize(Rosenbrock, Eigen::Vector2d(-1.2, 1));
  EXPECT_EQ(r.stop, NelderMeadStop::kConverged);
  EXPECT_NEAR(r.x[0], 1, kRosenbrockX);  // the minimiser (1, 1), f = 0
  EXPECT_NEAR(r.x[1], 1, kRosenbrockX);
  EXPECT_LT(r.f, 1e-10);
  EXPECT_LT(r.evaluations, 1000);
}

TEST(NelderMead, NeverExceedsTheEvaluationCapAndReturnsTheBestPointSeen) {
  for (int cap : {3, 4, 5, 17, 50, 51}) {
    double best = std::numeric_limits<double>::infinity();
    int calls = 0;
    auto f = [&](const double* x) {
      ++calls;
      const double v = Rosenbrock(x);
      best = std::min(best, v);
      return v;
    };
    NelderMead solver(2, Unstoppable(cap));
    const NelderMeadResult r = solver.Minimize(f, Eigen::Vector2d(-1.2, 1));
    EXPECT_EQ(calls, cap) << cap;
    EXPECT_EQ(r.evaluations, cap) << cap;
    EXPECT_EQ(r.stop, NelderMeadStop::kMaxEvaluations) << cap;
    EXPECT_EQ(r.f, best) << cap;
    EXPECT_EQ(Rosenbrock(r.x.data()), r.f) << cap;
  }
}

TEST(NelderMead, FindsTheMinimiserOfASevenParameterQuadratic) {
  // ε(α) = Σ w_i (α_i − a_i)², the size of the tracker's articulatory problem.
  const Eigen::VectorXd a = (Eigen::VectorXd(7) << 1.5, -0.5, 2, 0.25, -1, 0.75, -2).finished();
  const Eigen::VectorXd w = (Eigen::VectorXd(7) << 4, 1, 2, 0.5, 3, 1, 2).finished();
  auto f = [&](const double* x) {
    double s = 0;
    for (int i = 0; i < 7; ++i) s += w[i] * (x[i] - a[i]) * (x[i] - a[i]);
    return s;
  };
  NelderMeadOptions o;
  o.delta_r = 1e-14;
  o.delta_a = kOff;
  o.delta_d = 1e-7;
  o.max_evaluations = 20000;
  NelderMead solver(7, o);
  const NelderMeadResult r = solver.Minimize(f, Eigen::VectorXd::Zero(7));
  EXPECT_EQ(r.stop, NelderMeadStop::kConverged);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(r.x[i], a[i], kQuadraticX) << i;
}

TEST(NelderMead, TreatsANanCostAsInfinite) {
  // NaN for x < 0: the minimiser of x² on x ≥ 0 is 0; no NaN ever becomes the best.
  auto f = [](const double* x) { return x[0] < 0 ? std::nan("") : x[0] * x[0]; };
  NelderMead solver(1, NelderMeadOptions{});
  const NelderMeadResult r = solver.Minimize(f, Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_GE(r.x[0], 0);
  EXPECT_LE(r.x[0], 0.1);
  EXPECT_FALSE(std::isnan(r.f));
}

TEST(NelderMead, AllocatesNothingWhileIterating) {
  // The counter counts: one vector, at least one allocation.
  const long before = g_allocations.load();
  std::vector<double>* volatile probe = new std::vector<double>(100);  // volatile: not elided
  EXPECT_GE(g_allocations.load(), before + 1);
  delete probe;
  long first = -1, last = -1;
  auto f = [&](const double* x) {
    last = g_allocations.load();
    if (first < 0) first = last;
    return Rosenbrock(x);
  };
  NelderMead solver(2, Unstoppable(200));
  const NelderMeadResult r = solver.Minimize(f, Eigen::Vector2d(-1.2, 1));
  EXPECT_EQ(r.evaluations, 200);
  EXPECT_GT(r.shrinks + r.expansions + r.inside_contractions + r.outside_contractions, 10);
  EXPECT_EQ(last, first);  // no allocation between the first and the last evaluation
}

TEST(NelderMead, TrackingStepsAreHalfASigmaOneMillimetreAndOneDegree) {
  const std::vector<double> s = TrackingSimplexSteps{}.Steps(7, true);
  ASSERT_EQ(s.size(), 13u);
  EXPECT_EQ(s[0], 0.5);
  EXPECT_EQ(s[6], 0.5);
  EXPECT_EQ(s[7], 1.0);
  EXPECT_DOUBLE_EQ(s[10], 3.141592653589793 / 180);
  EXPECT_EQ(TrackingSimplexSteps{}.Steps(7, false).size(), 7u);
}

TEST(NelderMead, RejectsBadOptionsNamingThem) {
  auto message = [](NelderMeadOptions o, int n) {
    try {
      o.Check(n);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  NelderMeadOptions o;
  o.expansion = 0.9;
  EXPECT_NE(message(o, 2).find("'expansion'"), std::string::npos);
  o = {};
  o.contraction = 1;
  EXPECT_NE(message(o, 2).find("'contraction'"), std::string::npos);
  o = {};
  o.shrink = 0;
  EXPECT_NE(message(o, 2).find("'shrink'"), std::string::npos);
  o = {};
  o.reflection = 0;
  EXPECT_NE(message(o, 2).find("'reflection'"), std::string::npos);
  o = {};
  o.delta_d = -1;
  EXPECT_NE(message(o, 2).find("'delta_d'"), std::string::npos);
  o = {};
  o.delta_a = std::nan("");
  EXPECT_NE(message(o, 2).find("'delta_a'"), std::string::npos);
  o = {};
  o.max_evaluations = 2;
  EXPECT_NE(message(o, 2).find("'max_evaluations': expected at least 3"), std::string::npos);
  o = {};
  o.initial_steps = {1, 0};
  EXPECT_NE(message(o, 2).find("step 2"), std::string::npos);
  o.initial_steps = {1};
  EXPECT_NE(message(o, 2).find("expected 2 steps"), std::string::npos);
  EXPECT_EQ(message(NelderMeadOptions{}, 13), "no error");
  EXPECT_THROW(NelderMead(0), core::InputError);
  NelderMead solver(2);
  EXPECT_THROW(solver.Minimize(Rosenbrock, Eigen::Vector3d(0, 0, 0)), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
