#include "tracker/track/track_video.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <unordered_map>

#include "analysis/plot.h"
#include "core/error.h"
#include "core/json.h"
#include "core/progress.h"
#include "core/text.h"
#include "tracker/build/tsv_table.h"
#include "tracker/track/frame_cost.h"
#include "tracker/track/frame_source.h"
#include "tracker/track/local_least_squares.h"

namespace plavis::tracker {
namespace fs = std::filesystem;

const char* PoseModeName(PoseMode mode) { return mode == PoseMode::kFixed ? "fixed" : "estimated"; }

PoseMode ParsePoseMode(const std::string& name, const std::string& what) {
  if (name == "estimated") return PoseMode::kEstimated;
  if (name == "fixed") return PoseMode::kFixed;
  throw core::InputError(what + ": '" + name + "', expected estimated or fixed");
}

const char* OptimiserName(Optimiser optimiser) {
  return optimiser == Optimiser::kLevenbergMarquardt ? "levenberg-marquardt" : "nelder-mead";
}

Optimiser ParseOptimiser(const std::string& name, const std::string& what) {
  if (name == "nelder-mead") return Optimiser::kNelderMead;
  if (name == "levenberg-marquardt") return Optimiser::kLevenbergMarquardt;
  throw core::InputError(what + ": '" + name + "', expected nelder-mead or levenberg-marquardt");
}

void TrackOptions::Check() const {
  if (look != "beads" && look != "teleconference")
    throw core::InputError("--look: '" + look + "', expected beads or teleconference");
  if (roi_margin_px < 0) throw core::InputError("roi margin: expected ≥ 0 px");
  if (max_frames < 0) throw core::InputError("max frames: expected ≥ 0");
  if (!std::isfinite(start_time_s))
    throw core::InputError("--start-time: expected a finite number of seconds");
  if (fps && !(*fps > 0 && std::isfinite(*fps))) throw core::InputError("--fps: expected > 0");
  if (!(steps.alpha_sigma > 0) || !(steps.translation_mm > 0) || !(steps.rotation_deg > 0))
    throw core::InputError("initial simplex steps: expected > 0");
  search.Check();
  if (!OptimiserApplies(method, kind)) {
    throw core::InputError(
        std::string("--optimiser levenberg-marquardt: only for la_lin and la_cst, not ") +
        AppearanceKindName(kind) +
        " (a texture residual's size changes with the visible support S(p): docs/TRACKING.md)");
  }
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!finite_positive(difference_steps.alpha_sigma))
    throw core::InputError("--lm-step-alpha: expected > 0 σ");
  if (!finite_positive(difference_steps.translation_mm))
    throw core::InputError("--lm-step-mm: expected > 0 mm");
  if (!finite_positive(difference_steps.rotation_deg))
    throw core::InputError("--lm-step-deg: expected > 0°");
  const auto tolerance = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!tolerance(levenberg_marquardt.ftol))
    throw core::InputError("--lm-ftol: expected a finite value ≥ 0");
  if (!tolerance(levenberg_marquardt.xtol))
    throw core::InputError("--lm-xtol: expected a finite value ≥ 0");
  perturbation.Check();
  penalty.Check();
}

namespace {

using Clock = std::chrono::steady_clock;

/// The models a run needs, loaded once (immutable during the run).
struct LoadedModels {
  ShapeModel shape;
  std::optional<TextureModel> texture;
  std::optional<LocalAppearanceModel> local;
  RigidMotion start_pose;  ///< the pose of the reference image in training.tsv
};

/// The pose of the appearance model's reference viseme in MODEL/appearance/<look>/training.tsv
/// (the speaker sits as when the appearance was filmed: the start of the first frame's search).
RigidMotion ReferencePose(const fs::path& look_dir, const std::string& viseme) {
  const TsvTable training(look_dir / "training.tsv",
                          {"viseme", "split", "tx", "ty", "tz", "rx", "ry", "rz"});
  for (std::size_t r = 0; r < training.size(); ++r) {
    if (training.At(r, "viseme") != viseme) continue;
    RigidMotion pose;
    pose.t = {training.Number(r, "tx"), training.Number(r, "ty"), training.Number(r, "tz")};
    constexpr double kRad = M_PI / 180;
    pose.r = {training.Number(r, "rx") * kRad, training.Number(r, "ry") * kRad,
              training.Number(r, "rz") * kRad};
    return pose;
  }
  throw core::InputError(training.name() + ": no row for the reference viseme '" + viseme + "'");
}

LoadedModels LoadModels(const fs::path& model_dir, const TrackOptions& options) {
  LoadedModels m{LoadShapeModel(model_dir), {}, {}, {}};
  const fs::path dir = AppearanceModelDir(model_dir, options.look, options.kind);
  std::string reference;
  if (IsTextureKind(options.kind)) {
    m.texture = LoadTextureModel(dir, m.shape);
    reference = m.texture->reference_viseme;
  } else {
    m.local = LoadLocalAppearanceModel(dir, m.shape);
    reference = m.local->reference_viseme;
  }
  m.start_pose = ReferencePose(dir.parent_path(), reference);
  return m;
}

/// The analysed camera, by DLT on the take's own images of the calibration object; the frame
/// size must be the calibration image's when the folder has one.
CalibrationResult CalibrateCamera(const fs::path& calibration_dir, const FrameSource& frames) {
  CalibrationResult c =
      Calibrate("calibration " + calibration_dir.string(), ReadCalibrationFolder(calibration_dir));
  const fs::path image = calibration_dir / "image.png";
  if (fs::exists(image)) {
    const cv::Mat calib = cv::imread(image.string(), cv::IMREAD_UNCHANGED);
    if (!calib.empty() && (calib.cols != frames.width() || calib.rows != frames.height())) {
      throw core::InputError(core::Format(
          "%s: frames of %d × %d px, but the calibration image %s is %d × %d: the video was "
          "not filmed by the calibrated camera",
          frames.path().c_str(), frames.width(), frames.height(), image.c_str(), calib.cols,
          calib.rows));
    }
  }
  return c;
}

/// Bounding box of the projected `points_used` of the posture at (α, pose) (all points when
/// empty), grown by `margin`, clipped to the image.
cv::Rect FaceBox(const ShapeModel& shape, const std::vector<int>& points_used,
                 const Eigen::VectorXd& alpha, const RigidMotion& pose, const Matrix34& P,
                 int width, int height, int margin) {
  const Eigen::Matrix3Xd all = shape.SynthesizePoints(alpha);
  Eigen::Matrix3Xd points = all;
  if (!points_used.empty()) {
    points.resize(3, static_cast<Eigen::Index>(points_used.size()));
    for (std::size_t i = 0; i < points_used.size(); ++i)
      points.col(static_cast<Eigen::Index>(i)) = all.col(points_used[i]);
  }
  std::vector<float> uv(2 * points.cols());
  ProjectPoints(P, pose, points, uv.data());
  float u0 = 1e30f, v0 = 1e30f, u1 = -1e30f, v1 = -1e30f;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (!std::isfinite(uv[2 * i])) continue;
    u0 = std::min(u0, uv[2 * i]);
    u1 = std::max(u1, uv[2 * i]);
    v0 = std::min(v0, uv[2 * i + 1]);
    v1 = std::max(v1, uv[2 * i + 1]);
  }
  const cv::Rect box(cv::Point(static_cast<int>(std::floor(u0)) - margin,
                               static_cast<int>(std::floor(v0)) - margin),
                     cv::Point(static_cast<int>(std::ceil(u1)) + margin + 1,
                               static_cast<int>(std::ceil(v1)) + margin + 1));
  const cv::Rect clipped = box & cv::Rect(0, 0, width, height);
  if (clipped.empty())
    throw core::InputError("tracker: the face's projection left the image (track lost)");
  return clipped;
}

/// One frame's search: the cost of the chosen appearance model over that frame, and the stages
/// of SearchOptions (rigid pre-fit, coarse-to-fine simplex, restarts) around the optimiser.
class FrameFitter {
 public:
  FrameFitter(const LoadedModels& models, const Matrix34& P, const TrackOptions& options,
              bool with_pose)
      : models_(&models),
        P_(P),
        options_(options),
        layout_{static_cast<int>(models.shape.parameter_names().size()), with_pose} {
    solver_ = MakeSolver(1.0);
    if (models.texture) {
      texture_ =
          std::make_unique<TextureCost>(models.shape, *models.texture, P, layout_, options.sampling,
                                        options.penalty, options.normalisation);
    } else {
      local_ = std::make_unique<LocalAppearanceCost>(models.shape, *models.local, P, layout_,
                                                     options.penalty);
      filter_options_ = models.local->filter;
      filter_ = std::make_unique<LocalFilter>(filter_options_);
      if (options.method == Optimiser::kLevenbergMarquardt) {
        MinpackLmOptions lm = options.levenberg_marquardt;
        lm.max_evaluations = options.optimiser.max_evaluations;  // one budget N for both
        lm.difference_steps = options.difference_steps.Steps(layout_.alpha_count, with_pose);
        lm_ = std::make_unique<MinpackLm>(layout_.size(), local_->residual_count(), lm);
      }
    }
    const SearchOptions& search = options.search;
    for (const double scale : search.coarse_scales) coarse_.push_back(MakeSolver(scale));
    if (with_pose && search.rigid_prefit)
      rigid_ = std::make_unique<NelderMead>(6, RigidPrefitOptions(options.optimiser, search));
  }

  /// The frame to analyse; the local descriptors are filtered over the box of the selected
  /// points at (alpha, pose) grown by the margin (section 3.5): the pixels the search can reach.
  /// The pose is the one held when it is not estimated.
  void SetFrame(const cv::Mat& bgr, const Eigen::VectorXd& alpha, const RigidMotion& pose) {
    if (texture_) {
      texture_->SetFrame(&bgr);
      texture_->SetFixedPose(pose);
      return;
    }
    const cv::Rect roi = FaceBox(models_->shape, models_->local->points, alpha, pose, P_, bgr.cols,
                                 bgr.rows, options_.roi_margin_px);
    filter_->FilterFrame(bgr, roi, &planes_);
    local_->SetFrame(&planes_);
    local_->SetFixedPose(pose);
  }

  /// ε(p) on the current frame.
  double Cost(const double* p) { return texture_ ? (*texture_)(p) : (*local_)(p); }

  /// The pose prior against `reference` for the next searches (pose_prior.h).
  void SetPosePrior(const RigidMotion& reference) {
    if (texture_) {
      texture_->SetPosePrior(options_.search.pose_prior, reference);
    } else {
      local_->SetPosePrior(options_.search.pose_prior, reference);
    }
  }

  /// The frame's optimiser (Nelder-Mead or Levenberg-Marquardt) from `start`.
  NelderMeadResult Search(const Eigen::VectorXd& start) {
    if (lm_) return FitLocalLeastSquares(*lm_, *local_, start);
    return Simplex(*solver_, start);
  }

  /// The first frame's stages from (alpha, pose): the rigid pre-fit (then the frame filtered
  /// again at its pose), the coarse simplexes, the search, the restarts.
  NelderMeadResult FitFirst(const cv::Mat& bgr, const Eigen::VectorXd& alpha, RigidMotion pose) {
    NelderMeadResult total;
    SetFrame(bgr, alpha, pose);
    if (rigid_) {
      Accumulate(&total, RigidPrefit(alpha, pose));
      pose = layout_.Pose(total.x.data(), pose);
      SetFrame(bgr, alpha, pose);
    }
    Eigen::VectorXd start = layout_.Pack(alpha, pose);
    for (const auto& coarse : coarse_) {
      Accumulate(&total, Simplex(*coarse, start));
      start = total.x;
    }
    Accumulate(&total, Search(start));
    Restart(options_.search.first_frame_restarts, &total);
    return total;
  }

  /// A later frame's search from `start` (the frame set), then its restarts; `prior` are the
  /// evaluations already spent on the frame (choosing its start).
  NelderMeadResult FitNext(const Eigen::VectorXd& start, int prior) {
    NelderMeadResult run = Search(start);
    run.evaluations += prior;
    Restart(options_.search.restarts, &run);
    return run;
  }

  const ParameterLayout& layout() const { return layout_; }

 private:
  std::unique_ptr<NelderMead> MakeSolver(double scale) const {
    NelderMeadOptions nm = options_.optimiser;
    nm.initial_steps = options_.steps.Steps(layout_.alpha_count, layout_.with_pose);
    for (double& step : nm.initial_steps) step *= scale;
    return std::make_unique<NelderMead>(layout_.size(), nm);
  }

  NelderMeadResult Simplex(NelderMead& solver, const Eigen::VectorXd& start) {
    if (texture_) return solver.Minimize(*texture_, start);
    return solver.Minimize(*local_, start);
  }

  /// The pose alone, α held (search_stages.h).
  NelderMeadResult RigidPrefit(const Eigen::VectorXd& alpha, const RigidMotion& pose) {
    if (texture_) return FitPoseAlone(*rigid_, *texture_, layout_, alpha, pose);
    return FitPoseAlone(*rigid_, *local_, layout_, alpha, pose);
  }

  /// Up to `count` more Nelder-Mead runs from the best point (search_stages.h).
  void Restart(int count, NelderMeadResult* total) {
    if (count == 0) return;
    if (texture_) {
      RestartFromBest(*solver_, *texture_, count, options_.optimiser.delta_a, total);
    } else {
      RestartFromBest(*solver_, *local_, count, options_.optimiser.delta_a, total);
    }
  }

  const LoadedModels* models_;
  Matrix34 P_;
  TrackOptions options_;
  ParameterLayout layout_;
  std::unique_ptr<NelderMead> solver_;
  std::vector<std::unique_ptr<NelderMead>> coarse_;  // one per SearchOptions::coarse_scales
  std::unique_ptr<NelderMead> rigid_;                // set for the rigid pre-fit
  std::unique_ptr<TextureCost> texture_;
  std::unique_ptr<LocalAppearanceCost> local_;
  std::unique_ptr<MinpackLm> lm_;  // set for --optimiser levenberg-marquardt
  LocalFilterOptions filter_options_;
  std::unique_ptr<LocalFilter> filter_;
  DescriptorPlanes planes_;
};

/// A frame's estimate (α and pose).
struct Estimate {
  Eigen::VectorXd alpha;
  RigidMotion pose;
};

/// Where a frame's search starts, the frame set on `fitter` (except the first frame's, which
/// FitFirst sets), and the evaluations spent choosing it.
struct FrameStart {
  Eigen::VectorXd alpha;
  RigidMotion pose;
  int evaluations = 0;
  bool prediction_kept = false;
};

/// The constant-velocity prediction from the last two estimates.
Estimate Extrapolate(const Estimate& last, const Estimate& before) {
  Estimate e{2 * last.alpha - before.alpha, last.pose};
  e.pose.t = 2 * last.pose.t - before.pose.t;
  e.pose.r = 2 * last.pose.r - before.pose.r;
  return e;
}

/// The start of frame `index` (SearchOptions::prediction): the last estimate, or the
/// constant-velocity prediction from frame 2 on, unconditionally (the frame filtered at it) or
/// only when its ε on this frame is lower than the last estimate's (filtered at the last).
FrameStart ChooseStart(FrameFitter& fitter, const cv::Mat& bgr, int index, Prediction prediction,
                       const Estimate& last, const Estimate& before) {
  FrameStart s{last.alpha, last.pose};
  if (index == 0) return s;
  if (prediction == Prediction::kPrevious || index < 2) {
    fitter.SetFrame(bgr, s.alpha, s.pose);
    return s;
  }
  const Estimate predicted = Extrapolate(last, before);
  if (prediction == Prediction::kVelocity) {
    s.alpha = predicted.alpha;
    s.pose = predicted.pose;
    fitter.SetFrame(bgr, s.alpha, s.pose);
    return s;
  }
  fitter.SetFrame(bgr, last.alpha, last.pose);
  const ParameterLayout& layout = fitter.layout();
  // With the pose held, both candidates share it (the layout's p has α alone).
  const double at_last = fitter.Cost(layout.Pack(last.alpha, last.pose).data());
  const double at_predicted = fitter.Cost(layout.Pack(predicted.alpha, predicted.pose).data());
  s.evaluations = 2;
  if (at_predicted < at_last) {
    s.alpha = predicted.alpha;
    s.pose = predicted.pose;
    s.prediction_kept = true;
  }
  return s;
}

void Summarise(TrackResult* r) {
  const int n = static_cast<int>(r->evaluations.size());
  if (n == 0) return;
  std::vector<double> evals(r->evaluations.begin(), r->evaluations.end());
  std::sort(evals.begin(), evals.end());
  double sum = 0;
  for (double e : evals) sum += e;
  r->evals_mean = sum / n;
  r->evals_median = analysis::plot::Quantile(evals, 0.5);
  r->evals_p95 = analysis::plot::Quantile(evals, 0.95);
  std::vector<double> costs;
  for (const auto& f : r->trajectory.frames)
    if (std::isfinite(f.cost)) costs.push_back(f.cost);
  std::sort(costs.begin(), costs.end());
  r->cost_median = costs.empty() ? NAN : analysis::plot::Quantile(costs, 0.5);
  r->frames_per_second = r->seconds > 0 ? n / r->seconds : 0;
}

}  // namespace

TrackResult TrackVideo(const fs::path& video, const fs::path& model_dir,
                       const fs::path& calibration_dir, const TrackOptions& options) {
  options.Check();
  const auto t0 = Clock::now();
  // 1. The models, the frames and the analysed camera.
  const LoadedModels models = LoadModels(model_dir, options);
  FrameSourceOptions source_options;
  source_options.folder_fps = options.fps;
  FrameSource frames = FrameSource::Open(video, source_options);
  TrackResult result;
  result.calibration = CalibrateCamera(calibration_dir, frames);
  const Matrix34& P = result.calibration.P;
  const double fps = frames.fps().value_or(options.fps.value_or(50.0));
  int total = frames.frame_count().value_or(0);
  if (options.max_frames > 0 && (total == 0 || total > options.max_frames))
    total = options.max_frames;

  // 2. The fitters: (α, t, r) on the first frame; then the same, or α alone with the pose held.
  FrameFitter first_fitter(models, P, options, true);
  std::optional<FrameFitter> alpha_fitter;
  if (options.pose == PoseMode::kFixed) alpha_fitter.emplace(models, P, options, false);
  const int k = first_fitter.layout().alpha_count;
  result.trajectory.parameters = models.shape.parameter_names();
  result.optimiser = options.method;

  // 3. Frame by frame, warm-started (thesis section 3.4).
  core::Progress progress("track " + std::string(AppearanceKindName(options.kind)), total,
                          options.quiet);
  cv::Mat bgr;
  FramePerturber perturber(options.perturbation);
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(k), previous_alpha = alpha;
  RigidMotion pose = models.start_pose, previous_pose = pose;
  PoseReference reference(options.search.pose_prior, fps);
  int index = 0;
  while ((options.max_frames == 0 || index < options.max_frames) && frames.Next(bgr)) {
    perturber.Apply(index, bgr);
    FrameFitter& fitter = (index > 0 && alpha_fitter) ? *alpha_fitter : first_fitter;
    if (!reference.empty()) fitter.SetPosePrior(reference.pose());
    const FrameStart start = ChooseStart(fitter, bgr, index, options.search.prediction,
                                         {alpha, pose}, {previous_alpha, previous_pose});
    result.predictions_kept += start.prediction_kept;
    const NelderMeadResult fit =
        index == 0
            ? fitter.FitFirst(bgr, start.alpha, start.pose)
            : fitter.FitNext(fitter.layout().Pack(start.alpha, start.pose), start.evaluations);
    previous_alpha = alpha;
    previous_pose = pose;
    alpha = fit.x.head(k);
    pose = fitter.layout().Pose(fit.x.data(), start.pose);
    reference.Add(pose);
    TrajectoryFrame f;
    f.time_s = options.start_time_s + index / fps;
    f.frame = index;
    f.alpha = alpha;
    f.pose = pose;
    f.cost = fit.f;
    f.evals = fit.evaluations;
    result.trajectory.frames.push_back(f);
    result.evaluations.push_back(fit.evaluations);
    result.frames_at_budget += fit.stop == NelderMeadStop::kMaxEvaluations;
    progress.Update(++index);
  }
  progress.Finish();
  if (index == 0) throw core::InputError(video.string() + ": no frame to track");
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  Summarise(&result);
  return result;
}

std::string TrackSummaryJson(const TrackResult& r) {
  core::Json j;
  j["frames"] = r.trajectory.frames.size();
  j["seconds"] = r.seconds;
  j["frames_per_second"] = r.frames_per_second;
  j["evals_per_frame"] = {{"mean", r.evals_mean}, {"median", r.evals_median}, {"p95", r.evals_p95}};
  j["cost_median"] = r.cost_median;
  j["frames_at_budget"] = r.frames_at_budget;
  j["predictions_kept"] = r.predictions_kept;
  j["calibration_rms_px"] = r.calibration.rms_px;
  j["optimiser"] = OptimiserName(r.optimiser);
  return j.dump(2);
}

}  // namespace plavis::tracker
