#pragma once
// Tracking a video frame by frame (thesis chapter 3): for each frame, the control vector
// p = (α, t, r) minimising ε(p) (eq. 3.9) by Nelder-Mead (section 3.4.1; or, for the local
// appearance models, Levenberg-Marquardt on the residual vector: TrackOptions::method), the
// first frame from the neutral posture (α = 0), searched coarse to fine and restarted, every next
// frame warm-started from the previous estimate (thesis section 3.4; the stages: search_stages.h).
// The camera is calibrated by DLT on the take's images of the calibration object (never a true
// camera); the start pose is the pose of the appearance model's reference image. Output: a
// parameter trajectory (docs/TRAJECTORIES.md) with, per frame, ε and the evaluations spent.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tracker/appearance/appearance_model.h"
#include "tracker/appearance/training_set.h"
#include "tracker/build/calibration.h"
#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"
#include "tracker/model/trajectory.h"
#include "tracker/track/frame_perturbation.h"
#include "tracker/track/minpack_lm.h"
#include "tracker/track/nelder_mead.h"
#include "tracker/track/penalty.h"
#include "tracker/track/search_stages.h"

namespace plavis::tracker {

enum class PoseMode {
  kEstimated,  ///< (α, t, r) every frame (13 parameters)
  kFixed,      ///< (α, t, r) on the first frame, then α alone with that pose held (a head rest)
};
/// "estimated" / "fixed"; ParsePoseMode throws InputError naming `what` otherwise.
const char* PoseModeName(PoseMode mode);
PoseMode ParsePoseMode(const std::string& name, const std::string& what);

/// The optimiser of each frame's search (docs/TRACKING.md, "The optimiser study").
enum class Optimiser {
  kNelderMead,          ///< Lagarias et al. on ε (thesis 3.4.1): every appearance model
  kLevenbergMarquardt,  ///< MINPACK's on the residual vector (ε²): la_lin and la_cst only
};
/// "nelder-mead" / "levenberg-marquardt"; ParseOptimiser throws InputError naming `what`.
const char* OptimiserName(Optimiser optimiser);
Optimiser ParseOptimiser(const std::string& name, const std::string& what);
/// Whether `optimiser` can fit `kind`: Nelder-Mead every kind, Levenberg-Marquardt the local
/// appearance models (their residual has the constant size N_e = 8 l; a texture residual's
/// size changes with the visible support S(p)).
inline bool OptimiserApplies(Optimiser optimiser, AppearanceKind kind) {
  return optimiser == Optimiser::kNelderMead || !IsTextureKind(kind);
}

struct TrackOptions {
  AppearanceKind kind = AppearanceKind::kTexLin;
  std::string look = "beads";
  PoseMode pose = PoseMode::kEstimated;
  SearchOptions search;  ///< starts, pre-fit, coarse-to-fine and restarts
  /// Nelder-Mead, the default: it wins the optimiser study on accuracy (docs/TRACKING.md, "The
  /// optimiser study": Levenberg-Marquardt loses first frames far from the start).
  Optimiser method = Optimiser::kNelderMead;
  NelderMeadOptions optimiser;  ///< the thesis's stopping rules (δa, δr, δd, N)
  /// Levenberg-Marquardt's tolerances; its budget is optimiser.max_evaluations (one N for
  /// both methods), its difference steps `difference_steps`.
  MinpackLmOptions levenberg_marquardt;
  TrackingDifferenceSteps difference_steps;
  TrackingSimplexSteps steps;  ///< the initial simplex around each start
  PenaltyOptions penalty;      ///< λ, γ of eq. 3.10
  /// Texture models: how the analysed image is read at the texels' projections. Bilinear by
  /// default (not the thesis's nearest pixel, which the models are built with): ε is then
  /// continuous in p, where the nearest pixel makes it a staircase on whose steps Nelder-Mead
  /// stops; on the study's sentences tex_lin's error halves (docs/TRACKING.md "Reading the
  /// image").
  TextureSampling sampling = TextureSampling::kBilinear;
  /// Texture models: the analysed image and T(α) normalised by one mean intensity over the
  /// face's support (not the thesis's per-texel L, which divides the shading out): the
  /// shading shows the lower lip's protrusion and the head's distance on a bead-free face; on
  /// the study's teleconference sentences tex_lin's error falls from 1.11 to 0.42 mm
  /// (docs/TRACKING.md "The texture's normalisation").
  TextureNormalisation normalisation = TextureNormalisation::kFace;
  /// Local appearance: the filtered region is the bounding box of the selected points'
  /// projection at the frame's start, grown by this many pixels (the search moves the points
  /// within it; a point outside is read at the region's border).
  int roi_margin_px = 24;
  /// Frames to track (0 = all).
  int max_frames = 0;
  /// Time of the video's first frame on the trajectory's clock (s): frame k is at
  /// start_time_s + k / fps. A take of `plavis speaker record` starts `--lead` before its
  /// speech (take.json's t0_s, −0.25 s by default), so that its ground truth and its track
  /// share the audio's clock.
  double start_time_s = 0;
  /// The frame rate of a folder of images (a video has its own); unset: 50 Hz for a folder.
  std::optional<double> fps;
  /// Applied to every decoded frame before it is analysed (robustness studies: camera noise,
  /// a global illumination change); none by default.
  FramePerturbation perturbation;
  bool quiet = false;
  /// Throws core::InputError naming the option at fault and what is expected (the penalty's
  /// options included).
  void Check() const;
};

/// What a tracking run did.
struct TrackResult {
  Trajectory trajectory;
  CalibrationResult calibration;  ///< of the analysed camera
  double seconds = 0;             ///< end to end: decoding, filtering, fitting
  double frames_per_second = 0;
  std::vector<int> evaluations;  ///< per frame
  double evals_mean = 0, evals_median = 0, evals_p95 = 0;
  double cost_median = 0;
  int frames_at_budget = 0;  ///< frames one of whose searches stopped at max_evaluations
  int predictions_kept = 0;  ///< frames whose checked velocity prediction was kept
  Optimiser optimiser = Optimiser::kNelderMead;  ///< the method used
};

/// Tracks `video` (any video OpenCV reads, or a folder of numbered images) with the shape
/// model of `model_dir` and its appearance model options.kind of options.look, the camera
/// calibrated from `calibration_dir`. Progress on stderr unless options.quiet. Throws
/// InputError naming the file at fault: an unreadable video, a model folder without that
/// appearance model or look, a frame size that does not match the calibration images.
TrackResult TrackVideo(const std::filesystem::path& video, const std::filesystem::path& model_dir,
                       const std::filesystem::path& calibration_dir, const TrackOptions& options);

/// TrackResult as the JSON `plavis track --json` prints: frames, frames_per_second,
/// evals_per_frame {mean, median, p95}, cost_median, frames_at_budget, calibration_rms_px,
/// optimiser.
std::string TrackSummaryJson(const TrackResult& result);

}  // namespace plavis::tracker
