#include "cli/search_options.h"

#include "core/error.h"

namespace plavis::cli {

void AddSearchOptions(CLI::App* c, SearchArgs* args) {
  tracker::SearchOptions& o = args->options;
  c->add_option("--prediction", args->prediction,
                "Start of each frame's search after the first: previous (the previous estimate, "
                "as the thesis), velocity (plus the last change) or velocity-checked (that, kept "
                "only when its cost on the new frame is lower)")
      ->capture_default_str();
  c->add_option("--rigid-prefit", o.rigid_prefit,
                "First frame: fit the pose alone (α = 0) from the reference pose before the full "
                "search (true/false)")
      ->capture_default_str();
  c->add_option("--rigid-step-mm", o.rigid_step_mm,
                "Rigid pre-fit: initial simplex step of each translation (mm)")
      ->capture_default_str();
  c->add_option("--rigid-step-deg", o.rigid_step_deg,
                "Rigid pre-fit: initial simplex step of each rotation (°)")
      ->capture_default_str();
  c->add_option("--coarse-scales", args->coarse_scales,
                "First frame: comma-separated scales (> 1) of the initial simplex steps, searched "
                "in turn before the steps themselves, or none")
      ->capture_default_str();
  c->add_option("--first-frame-restarts", o.first_frame_restarts,
                "First frame: restarts of Nelder-Mead from its best point (0-20; they stop when "
                "one no longer lowers the cost by a relative δa)")
      ->capture_default_str();
  c->add_option("--restarts", o.restarts,
                "Frames after the first: restarts of Nelder-Mead from its best point (0-20)")
      ->capture_default_str();
  tracker::PosePriorOptions& prior = o.pose_prior;
  c->add_option("--pose-prior", prior.weight,
                "Frames after the first, pose estimated: the weight μ of the temporal prior on "
                "the pose, ε (1 + μ q) with q the squared distance to the recent poses in units "
                "of --pose-prior-mm and --pose-prior-deg (0: none, the thesis's cost)")
      ->capture_default_str();
  c->add_option("--pose-prior-mm", prior.scale_mm, "Pose prior: the scale of each translation")
      ->capture_default_str();
  c->add_option("--pose-prior-deg", prior.scale_deg, "Pose prior: the scale of each rotation")
      ->capture_default_str();
  c->add_option("--pose-prior-tau", prior.time_constant_s,
                "Pose prior: the time constant (s) of the average of the past poses it pulls "
                "towards (0: the previous frame's pose)")
      ->capture_default_str();
}

tracker::SearchOptions ParseSearchArgs(const SearchArgs& args) {
  tracker::SearchOptions o = args.options;
  o.prediction = tracker::ParsePrediction(args.prediction, "--prediction");
  o.coarse_scales = tracker::ParseCoarseScales(args.coarse_scales, "--coarse-scales");
  o.Check();
  return o;
}

}  // namespace plavis::cli
