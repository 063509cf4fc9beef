// `plavis appearance build`: the speaker's appearance models of one look (thesis chapter 2).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "core/error.h"
#include "core/text.h"
#include "tracker/appearance/appearance_builder.h"

namespace plavis::cli {
namespace {

struct AppearanceArgs {
  std::string session;
  std::string model;
  std::string look = "beads";
  std::string kinds = "tex_lin,tex_cst,la_lin,la_cst";
  std::string sampling = "nearest";
  double texel_mm = tracker::TextureSpaceOptions{}.texel_mm;
  double sigma_px = 0;
  int rigid_points = tracker::AppearanceBuildOptions{}.rigid_points;
  std::string reference;
  bool json = false;
  bool quiet = false;
};

void RunBuild(const AppearanceArgs& args) {
  tracker::AppearanceBuildOptions options;
  options.look = args.look;
  options.kinds.clear();
  for (const auto kind : core::Split(args.kinds, ',')) {
    const auto k = tracker::ParseAppearanceKind(std::string(core::Trim(kind)), "--kinds");
    if (std::find(options.kinds.begin(), options.kinds.end(), k) == options.kinds.end())
      options.kinds.push_back(k);
  }
  options.texture_sampling = tracker::ParseTextureSampling(args.sampling, "--texture-sampling");
  options.texture.texel_mm = args.texel_mm;
  options.sigma_px = args.sigma_px;
  options.rigid_points = args.rigid_points;
  options.training.reference_viseme = args.reference;
  options.quiet = args.quiet;
  const core::Json report = tracker::BuildAppearanceModels(args.session, args.model, options);
  std::fprintf(stderr, "wrote %s/appearance/%s: %s in %.1f s\n", args.model.c_str(),
               args.look.c_str(), args.kinds.c_str(), report["seconds"]["total"].get<double>());
  if (args.json) std::cout << report.dump(2) << "\n";
}

}  // namespace

void AddAppearanceCommands(CLI::App& app) {
  auto* appearance = app.add_subcommand(
      "appearance", "Build the speaker's appearance models (texture and local appearance)");
  appearance->require_subcommand(1);
  auto args = std::make_shared<AppearanceArgs>();
  auto* b = appearance->add_subcommand(
      "build",
      "Build tex_lin, tex_cst, la_lin, la_cst of one look from a session filmed with the "
      "tracking camera (thesis chapter 2); writes MODEL/appearance/LOOK/");
  b->add_option("SESSION", args->session,
                "Session folder with tracking/LOOK/ (plavis speaker synth)")
      ->required();
  b->add_option("--model", args->model, "Model folder (plavis model build)")->required();
  b->add_option("--look", args->look, "beads or teleconference")->capture_default_str();
  b->add_option("--kinds", args->kinds, "Comma-separated kinds to build")->capture_default_str();
  b->add_option("--texture-sampling", args->sampling,
                "Reading images into texture space: nearest (the thesis) or bilinear")
      ->capture_default_str();
  b->add_option("--texel-mm", args->texel_mm, "Side of a texel on the neutral face (mm)")
      ->capture_default_str();
  b->add_option("--sigma", args->sigma_px,
                "σ0 of the local descriptors in px (0: 5.4174 px scaled by the camera's px/mm "
                "over 3 px/mm)")
      ->capture_default_str();
  b->add_option("--rigid-points", args->rigid_points,
                "Rigid points added to la_lin and la_cst (forehead, brows, eye corners, nose: "
                "points the articulation does not move), which pin the head pose; 0: the "
                "thesis's selection alone")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  b->add_option("--reference", args->reference,
                "Reference image of tex_cst and la_cst (default: rest, else the viseme "
                "closest to the neutral posture)");
  b->add_flag("--json", args->json, "Print appearance-report.json on stdout");
  b->add_flag("--quiet", args->quiet, "No progress bars");
  b->callback([args] { RunBuild(*args); });
}

}  // namespace plavis::cli
