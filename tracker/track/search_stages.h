#pragma once
// How each frame's search is started and repeated around the optimiser (docs/TRACKING.md, "The
// search stages"): the start of the frames after the first (the previous estimate, or a constant-
// velocity prediction), and the first frame's stages (a rigid pre-fit of the pose alone, a
// coarse-to-fine initial simplex, restarts of Nelder-Mead from its best point). The first
// frame starts far from its solution (the neutral posture at the appearance model's reference
// pose), every next frame near it.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tracker/model/camera.h"
#include "tracker/track/frame_cost.h"
#include "tracker/track/nelder_mead.h"
#include "tracker/track/pose_prior.h"

namespace plavis::tracker {

/// The start of each frame's search after the first.
enum class Prediction {
  kPrevious,  ///< the previous frame's estimate (the thesis)
  kVelocity,  ///< the previous estimate plus the last frame-to-frame change (constant velocity)
  /// The constant-velocity prediction, kept only when its ε on the new frame is lower than the
  /// previous estimate's (two evaluations more per frame, counted).
  kVelocityChecked,
};
const char* PredictionName(Prediction prediction);
Prediction ParsePrediction(const std::string& name, const std::string& what);

/// How each frame's search is started and repeated (docs/TRACKING.md, "The search stages"): the
/// first frame starts far from its solution (the neutral posture at the appearance model's
/// reference pose), every next frame near it. Every stage is a search with the thesis's stopping
/// rules and its own budget N (Nelder-Mead, but for the frame's own search with --optimiser
/// levenberg-marquardt); a frame's evaluations are the sum over its stages.
struct SearchOptions {
  /// Frames after the first: the start of the search.
  Prediction prediction = Prediction::kPrevious;
  /// First frame: a rigid pre-fit, the pose alone (α held at 0, 6 parameters) from the reference
  /// pose, with an initial simplex of rigid_step_mm per translation and rigid_step_deg per
  /// rotation, before the full search starts from its pose.
  bool rigid_prefit = false;
  double rigid_step_mm = 2.0;   ///< about the takes' offset from the reference pose (2.7 mm RMS)
  double rigid_step_deg = 2.0;  ///< (2° RMS per axis: docs/TRACKING-STUDY.md)
  /// First frame: coarse-to-fine initial simplex. The full search runs first with the simplex
  /// steps (TrackOptions::steps) multiplied by each of these scales in turn, each from the
  /// previous result, then with the steps themselves. Empty (the default): none. Each scale > 1.
  /// With {4, 2} and 3 restarts (below) a lone first frame is 1.1-2.5× more accurate in six of
  /// eight cells of the study of the search stages, but the sentences are not (docs/TRACKING.md):
  /// off by default.
  std::vector<double> coarse_scales;
  /// First frame: Nelder-Mead restarted this many times more from its best point, with a fresh
  /// initial simplex; the restarts end early when one lowers ε by a relative δa or less.
  int first_frame_restarts = 0;
  /// Frames after the first: the same restarts.
  int restarts = 0;
  /// Frames after the first, when the pose is estimated: the temporal prior on the pose
  /// (pose_prior.h; not in the thesis).
  PosePriorOptions pose_prior;
  /// Throws core::InputError naming the option at fault (its command-line name) and what is
  /// expected.
  void Check() const;
};

/// "4,2" → {4, 2}; "" or "none" → none. Throws core::InputError naming `what` for a field that is
/// not a number (SearchOptions::Check checks the values).
std::vector<double> ParseCoarseScales(const std::string& list, const std::string& what);

/// The rigid pre-fit's Nelder-Mead settings: `base` (the stopping rules, N) with the initial
/// simplex rigid_step_mm along tx ty tz and rigid_step_deg (in radians) along rx ry rz.
NelderMeadOptions RigidPrefitOptions(const NelderMeadOptions& base, const SearchOptions& search);

/// The rigid pre-fit: minimises `cost` (ε of p = (α, t, r) in `layout`, which must hold the
/// pose) over the 6 pose values alone, α held at `alpha`, by `solver` (dimension 6) from `pose`.
/// The result's x is the whole p (size layout.size()) of the best point.
NelderMeadResult FitPoseAlone(NelderMead& solver, CostFunctionRef cost,
                              const ParameterLayout& layout, const Eigen::VectorXd& alpha,
                              const RigidMotion& pose);

/// Adds one run of a frame's search to its total: the evaluations and iterations summed, the
/// better point kept (the run's when the total has none yet), stop = max_evaluations when any
/// run stopped at the budget.
void Accumulate(NelderMeadResult* total, const NelderMeadResult& run);

/// Up to `count` more runs of `solver` from the total's best point (a fresh initial simplex
/// each), accumulated; they end early when a run does not lower ε by more than a relative
/// `delta_a`, (before − after) / (|before| + |after|) ≤ δa (the δa rule's measure).
void RestartFromBest(NelderMead& solver, CostFunctionRef cost, int count, double delta_a,
                     NelderMeadResult* total);

}  // namespace plavis::tracker
