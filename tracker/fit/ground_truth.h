#pragma once
// The ground-truth trajectory of a recording (thesis section 4.1.2.1): the shape model
// inverted on the 3D points of every frame, warm-started from the previous frame, then
// smoothed lightly in time.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tracker/fit/inversion.h"
#include "tracker/model/shape_model.h"
#include "tracker/model/trajectory.h"

namespace plavis::tracker {

/// The temporal filter: a centred binomial kernel of 2·half_width + 1 taps, C(2h, k) / 4^h,
/// gain cos^(2h)(π f / fs). Default h = 1, [1 2 1] / 4: −3 dB at 0.18 fs (9.1 Hz at 50 Hz),
/// white noise variance × 0.375; h = 2, [1 4 6 4 1] / 16: −3 dB at 0.13 fs (6.5 Hz), × 0.27.
/// h = 1 because on the virtual speaker's noise-free [aba] the inversion's RMS error per
/// frame rises from 0.53 mm (max, unsmoothed) to 0.54 mm with h = 1 but to 0.68 mm with
/// h = 2 (the lips close within 5 frames): the light smoothing of the thesis is meant to take
/// out the labelling jitter, not the articulation (docs/notes-fit.md). At the ends the series
/// is continued by point reflection (x[−k] = 2 x[0] − x[k]), so that constants and ramps pass
/// unchanged up to the ends and the end samples are kept as they are. h = 0: no smoothing.
struct SmoothingOptions {
  int half_width = 1;
  InversionOptions inversion;  ///< for every frame
  /// Throws core::InputError naming the parameter at fault and what is expected.
  void Check() const;
};

/// The filter's taps (2·half_width + 1 values summing to 1).
std::vector<double> BinomialTaps(int half_width);

/// Smooths each column of `series` (rows = frames) with the filter above. Series shorter than
/// the kernel are filtered with the reflection repeated as needed (a single row is unchanged).
Eigen::MatrixXd SmoothSeries(const Eigen::MatrixXd& series, const SmoothingOptions& options);

/// Inverts the model on each frame (frame k at time k / fps; frame k + 1 warm-started from
/// frame k), smooths α, t and r in time, and returns the trajectory. `cost` of a frame is the
/// RMS residual (mm) of the SMOOTHED parameters against that frame's observed points (the
/// error of what is delivered), `evals` the residual evaluations of its inversion. Throws
/// InputError for no frame, fps ≤ 0, bad options, or a frame that cannot be inverted (naming
/// the frame).
Trajectory GroundTruthTrajectory(const ShapeModel& model,
                                 const std::vector<Eigen::Matrix3Xd>& observed_frames, double fps,
                                 const SmoothingOptions& options = {});

}  // namespace plavis::tracker
