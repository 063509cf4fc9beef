// `plavis track`: 3D face movements from a video by analysis-by-synthesis (thesis chapter 3;
// tracker/track/track_video.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/search_options.h"
#include "tracker/track/track_video.h"

namespace plavis::cli {
namespace {

struct TrackArgs {
  std::string video, model, appearance = "tex_lin", calibration, out;
  std::string pose = "estimated", sampling = "bilinear";
  std::string normalisation =
      tracker::TextureNormalisationName(tracker::TrackOptions{}.normalisation);
  std::string optimiser = "nelder-mead";
  tracker::TrackOptions options;
  SearchArgs search;
  bool json = false;
};

void RunTrack(TrackArgs& args) {
  tracker::TrackOptions& o = args.options;
  o.kind = tracker::ParseAppearanceKind(args.appearance, "--appearance");
  o.pose = tracker::ParsePoseMode(args.pose, "--pose");
  o.search = ParseSearchArgs(args.search);
  o.method = tracker::ParseOptimiser(args.optimiser, "--optimiser");
  o.sampling = tracker::ParseTextureSampling(args.sampling, "--texture-sampling");
  o.normalisation =
      tracker::ParseTextureNormalisation(args.normalisation, "--texture-normalisation");
  const tracker::TrackResult r = tracker::TrackVideo(args.video, args.model, args.calibration, o);
  tracker::WriteTrajectory(r.trajectory, args.out);
  std::fprintf(stderr,
               "tracked %zu frames with %s (%s) in %.2f s (%.1f frames/s), %.0f evaluations per "
               "frame (median; p95 %.0f), ε median %.4g, camera RMS %.2f px → %s\n",
               r.trajectory.frames.size(), args.appearance.c_str(),
               tracker::OptimiserName(r.optimiser), r.seconds, r.frames_per_second, r.evals_median,
               r.evals_p95, r.cost_median, r.calibration.rms_px, args.out.c_str());
  if (args.json) std::cout << tracker::TrackSummaryJson(r) << "\n";
}

}  // namespace

namespace {

/// What to track and with which models: the video, the models, the camera, the pose, the
/// pre-fit's search and the texture sampling.
void AddTrackInputs(CLI::App* t, TrackArgs* args) {
  tracker::TrackOptions& o = args->options;
  t->add_option("VIDEO", args->video,
                "A video OpenCV reads (MP4, WebM, AVI…) or a folder of "
                "numbered images")
      ->required();
  t->add_option("--model", args->model,
                "Model folder with its appearance models (plavis "
                "appearance build)")
      ->required();
  t->add_option("--appearance", args->appearance, "tex_lin, tex_cst, la_lin or la_cst")
      ->capture_default_str();
  t->add_option("--look", o.look, "Appearance models of this look: beads or teleconference")
      ->capture_default_str();
  t->add_option("--calibration", args->calibration,
                "The camera's calibration folder: object.tsv and labels.tsv of the calibration "
                "object filmed by the same camera (e.g. TAKE/calibration)")
      ->required();
  t->add_option("--pose", args->pose,
                "estimated (head pose every frame) or fixed (estimated on the first frame, then "
                "held: a head rest)")
      ->capture_default_str();
  AddSearchOptions(t, &args->search);
  t->add_option("--texture-sampling", args->sampling,
                "Texture models: how the analysed image is read, bilinear (continuous ε) or "
                "nearest (the thesis's pixel, as the models are built)")
      ->capture_default_str();
  t->add_option("--texture-normalisation", args->normalisation,
                "Texture models: intensity normalisation, face (one mean intensity over the "
                "face: the shading is kept) or texel (each texel by its own, the thesis's)")
      ->capture_default_str();
}

/// The optimiser and its stopping rules and steps.
void AddOptimiserOptions(CLI::App* t, TrackArgs* args) {
  tracker::TrackOptions& o = args->options;
  t->add_option("--optimiser", args->optimiser,
                "nelder-mead (the thesis's, every model) or levenberg-marquardt (la_lin, la_cst)")
      ->capture_default_str();
  t->add_option("--max-evals", o.optimiser.max_evaluations,
                "Evaluations per frame at most (N), for either optimiser")
      ->capture_default_str();
  t->add_option("--delta-a", o.optimiser.delta_a, "Nelder-Mead stop: relative cost spread (δa)")
      ->capture_default_str();
  t->add_option("--delta-r", o.optimiser.delta_r, "Nelder-Mead stop: cost spread (δr)")
      ->capture_default_str();
  t->add_option("--delta-d", o.optimiser.delta_d, "Nelder-Mead stop: simplex size (δd)")
      ->capture_default_str();
  t->add_option("--step-alpha", o.steps.alpha_sigma, "Initial simplex step of each α (σ)")
      ->capture_default_str();
  t->add_option("--step-mm", o.steps.translation_mm, "Initial simplex step of each translation")
      ->capture_default_str();
  t->add_option("--step-deg", o.steps.rotation_deg, "Initial simplex step of each rotation")
      ->capture_default_str();
  t->add_option("--lm-ftol", o.levenberg_marquardt.ftol,
                "Levenberg-Marquardt stop: relative reduction of ε² per step (MINPACK's ftol)")
      ->capture_default_str();
  t->add_option("--lm-xtol", o.levenberg_marquardt.xtol,
                "Levenberg-Marquardt stop: relative step size (MINPACK's xtol)")
      ->capture_default_str();
  t->add_option("--lm-step-alpha", o.difference_steps.alpha_sigma,
                "Levenberg-Marquardt: finite-difference step of each α (σ)")
      ->capture_default_str();
  t->add_option("--lm-step-mm", o.difference_steps.translation_mm,
                "Levenberg-Marquardt: finite-difference step of each translation")
      ->capture_default_str();
  t->add_option("--lm-step-deg", o.difference_steps.rotation_deg,
                "Levenberg-Marquardt: finite-difference step of each rotation")
      ->capture_default_str();
}

/// The penalty and the frames to track.
void AddPenaltyAndFrameOptions(CLI::App* t, TrackArgs* args) {
  tracker::TrackOptions& o = args->options;
  t->add_option("--lambda", o.penalty.lambda, "Penalty λ (eq. 3.10)")->capture_default_str();
  t->add_option("--gamma", o.penalty.gamma, "Penalty γ (eq. 3.10), in σ")->capture_default_str();
  t->add_option("--max-frames", o.max_frames, "Track only the first N frames (0 = all)")
      ->capture_default_str();
  t->add_option("--start-time", o.start_time_s,
                "Time of the first frame on the trajectory's clock, s (a take of plavis speaker "
                "record: its take.json's t0_s, e.g. -0.25)")
      ->capture_default_str();
  t->add_option("--fps", o.fps,
                "Frame rate of a folder of images (default 50; a video has its own)");
}

/// The perturbation of every frame (robustness studies).
void AddPerturbationOptions(CLI::App* t, TrackArgs* args) {
  tracker::TrackOptions& o = args->options;
  t->add_option("--noise-sigma", o.perturbation.noise_sigma,
                "Perturb every frame before analysis: Gaussian camera noise, σ in grey levels "
                "per channel (0-128; robustness studies)")
      ->capture_default_str();
  t->add_option("--gain", o.perturbation.gain,
                "Perturb every frame: multiply each channel by this gain (a global illumination "
                "change; > 0, ≤ 10)")
      ->capture_default_str();
  t->add_option("--offset", o.perturbation.offset,
                "Perturb every frame: add this many grey levels to each channel (-255-255)")
      ->capture_default_str();
  t->add_option("--seed", o.perturbation.seed, "Seed of the --noise-sigma noise (with the frame)")
      ->capture_default_str();
}

}  // namespace

void AddTrackCommand(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  auto* t = app.add_subcommand(
      "track",
      "Track the 7 articulatory parameters (and the head pose) in every frame of a video by "
      "fitting the speaker's shape and appearance models (thesis chapter 3)");
  AddTrackInputs(t, args.get());
  AddOptimiserOptions(t, args.get());
  AddPenaltyAndFrameOptions(t, args.get());
  AddPerturbationOptions(t, args.get());
  t->add_option("--out", args->out, "Trajectory TSV to write (docs/TRAJECTORIES.md)")->required();
  t->add_flag("--json", args->json,
              "Print frames, frames_per_second, evals_per_frame {mean, median, p95}, cost_median");
  t->add_flag("--quiet", args->options.quiet, "No progress bar");
  t->callback([args] { RunTrack(*args); });
}

}  // namespace plavis::cli
