#pragma once
// One frame's search by Levenberg-Marquardt on the local appearance residual (frame_cost.h:
// LocalAppearanceCost::Residuals, ‖r‖ = ε), for `plavis track --optimiser levenberg-marquardt`
// and the study's single-image fits; reported in the fields of a Nelder-Mead result that these
// callers read, so that both optimisers fill the same trajectory columns.

#include <Eigen/Core>

#include "tracker/track/frame_cost.h"
#include "tracker/track/minpack_lm.h"
#include "tracker/track/nelder_mead.h"

namespace plavis::tracker {

/// Minimises ε = ‖r‖ by `solver` (sized for cost.residual_count()) from `start` (the cost's frame
/// and fixed pose set): x, f = ε at x, evaluations (the Jacobians' included), iterations (accepted
/// steps), stop (max_evaluations when the budget ran out, else converged; reflections etc. stay 0).
NelderMeadResult FitLocalLeastSquares(MinpackLm& solver, LocalAppearanceCost& cost,
                                      const Eigen::Ref<const Eigen::VectorXd>& start);

}  // namespace plavis::tracker
