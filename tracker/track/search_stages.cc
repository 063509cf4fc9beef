#include "tracker/track/search_stages.h"

#include <cmath>
#include <numbers>
#include <string_view>

#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

const char* PredictionName(Prediction prediction) {
  switch (prediction) {
    case Prediction::kVelocity:
      return "velocity";
    case Prediction::kVelocityChecked:
      return "velocity-checked";
    case Prediction::kPrevious:
      break;
  }
  return "previous";
}

Prediction ParsePrediction(const std::string& name, const std::string& what) {
  if (name == "previous") return Prediction::kPrevious;
  if (name == "velocity") return Prediction::kVelocity;
  if (name == "velocity-checked") return Prediction::kVelocityChecked;
  throw core::InputError(what + ": '" + name +
                         "', expected previous, velocity or velocity-checked");
}

std::vector<double> ParseCoarseScales(const std::string& list, const std::string& what) {
  std::vector<double> scales;
  if (core::Trim(list).empty() || core::Trim(list) == "none") return scales;
  for (const std::string_view item : core::Split(list, ',')) {
    const std::string text(core::Trim(item));
    const auto v = core::ParseDouble(text);
    if (!v)
      throw core::InputError(what + ": '" + text + "', expected a comma-separated list of numbers");
    scales.push_back(*v);
  }
  return scales;
}

void SearchOptions::Check() const {
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (rigid_prefit && !finite_positive(rigid_step_mm))
    throw core::InputError("--rigid-step-mm: expected a finite step > 0 mm");
  if (rigid_prefit && !finite_positive(rigid_step_deg))
    throw core::InputError("--rigid-step-deg: expected a finite step > 0°");
  for (const double scale : coarse_scales) {
    if (!(std::isfinite(scale) && scale > 1))
      throw core::InputError(
          core::Format("--coarse-scales: %g, expected scales > 1 (the steps themselves come "
                       "last)",
                       scale));
  }
  if (first_frame_restarts < 0 || first_frame_restarts > 20)
    throw core::InputError("--first-frame-restarts: expected 0 to 20");
  if (restarts < 0 || restarts > 20) throw core::InputError("--restarts: expected 0 to 20");
  pose_prior.Check();
}

NelderMeadOptions RigidPrefitOptions(const NelderMeadOptions& base, const SearchOptions& search) {
  NelderMeadOptions o = base;
  const double rad = search.rigid_step_deg * std::numbers::pi / 180.0;
  o.initial_steps = {
      search.rigid_step_mm, search.rigid_step_mm, search.rigid_step_mm, rad, rad, rad};
  return o;
}

NelderMeadResult FitPoseAlone(NelderMead& solver, CostFunctionRef cost,
                              const ParameterLayout& layout, const Eigen::VectorXd& alpha,
                              const RigidMotion& pose) {
  if (!layout.with_pose || solver.dimension() != 6)
    throw core::InputError("rigid pre-fit: expected a layout with the pose and a 6-D solver");
  Eigen::VectorXd p = layout.Pack(alpha, pose);
  const int k = layout.alpha_count;
  const auto pose_cost = [&p, &cost, k](const double* q) {
    for (int i = 0; i < 6; ++i) p[k + i] = q[i];
    return cost(p.data());
  };
  const Eigen::VectorXd start = p.tail(6);
  NelderMeadResult r = solver.Minimize(pose_cost, start);
  p.tail(6) = r.x;
  r.x = p;
  return r;
}

void Accumulate(NelderMeadResult* total, const NelderMeadResult& run) {
  const bool first = total->x.size() == 0;
  total->evaluations += run.evaluations;
  total->iterations += run.iterations;
  if (first || run.f < total->f) {
    total->x = run.x;
    total->f = run.f;
  }
  if (run.stop == NelderMeadStop::kMaxEvaluations) total->stop = NelderMeadStop::kMaxEvaluations;
}

void RestartFromBest(NelderMead& solver, CostFunctionRef cost, int count, double delta_a,
                     NelderMeadResult* total) {
  for (int i = 0; i < count; ++i) {
    const double before = total->f;
    Accumulate(total, solver.Minimize(cost, total->x));
    const double after = total->f;
    const double scale = std::abs(before) + std::abs(after);
    if (!(after < before) || !(scale > 0) || (before - after) / scale <= delta_a) break;
  }
}

}  // namespace plavis::tracker
