#include "tracker/track/local_least_squares.h"

#include <cmath>

namespace plavis::tracker {

NelderMeadResult FitLocalLeastSquares(MinpackLm& solver, LocalAppearanceCost& cost,
                                      const Eigen::Ref<const Eigen::VectorXd>& start) {
  const MinpackLmResult lm =
      solver.Minimize([&cost](const double* p, double* r) { cost.Residuals(p, r); }, start);
  NelderMeadResult fit;
  fit.x = lm.x;
  fit.f = std::sqrt(lm.squared_norm);  // ‖r‖ = ε (frame_cost.h)
  fit.evaluations = lm.evaluations;
  fit.iterations = lm.iterations;
  fit.stop = lm.stop == MinpackLmStop::kMaxEvaluations ? NelderMeadStop::kMaxEvaluations
                                                       : NelderMeadStop::kConverged;
  return fit;
}

}  // namespace plavis::tracker
