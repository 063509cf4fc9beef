// `plavis model ...`: building and looking at a speaker's shape model.
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "core/atomic_output.h"
#include "core/error.h"
#include "core/image.h"
#include "tracker/build/model_builder.h"
#include "tracker/model/preview.h"

namespace plavis::cli {
namespace {

struct BuildArgs {
  std::string session;
  std::string out;
  std::string reference;
  std::string dlt = "normalised";
  bool no_refine = false;
  bool json = false;
  bool quiet = false;
};

void RunBuild(const BuildArgs& args) {
  core::PrepareOutputParent(args.out);
  tracker::BuildOptions options;
  options.reference_viseme = args.reference;
  options.quiet = args.quiet;
  if (args.dlt == "thesis") {
    options.calibration.method = tracker::DltMethod::kThesis;
  } else if (args.dlt != "normalised") {
    throw core::InputError("--dlt: expected 'thesis' (eq. 1.6) or 'normalised', got '" + args.dlt +
                           "'");
  }
  options.calibration.refine = !args.no_refine;
  const tracker::SessionData session = tracker::ReadSession(args.session);
  const tracker::BuildResult result = tracker::BuildModel(session, options);
  tracker::WriteModelFolder(result, session, args.out);
  const auto& r = result.report;
  std::fprintf(stderr,
               "wrote %s: %d points, 7 parameters explain %.1f %% of the variance, median "
               "modelling error %.2f mm\n",
               args.out.c_str(), result.pca.model.point_count(),
               r["variance_explained"]["cumulative"].get<double>(),
               r["modelling_error_median_mm"].get<double>());
  if (args.json) std::cout << r.dump(2) << "\n";
}

struct ShowArgs {
  std::string model;
  std::string param = "jaw1";
  double sigma = 2;
  std::string out;
};

void RunShow(const ShowArgs& args) {
  if (!(args.sigma > 0 && args.sigma <= 5))
    throw core::InputError("--sigma: expected a value in (0, 5]");
  core::PrepareOutputParent(args.out);
  const tracker::ShapeModel model = tracker::LoadShapeModel(args.model);
  tracker::PreviewOptions fit;
  fit.mm_per_px = 0;  // framed on the model's mean posture
  core::WritePng(args.out, tracker::RenderNomogram(model, args.param, args.sigma, fit));
  std::fprintf(stderr, "wrote %s\n", args.out.c_str());
}

}  // namespace

void AddModelCommands(CLI::App& app) {
  auto* model =
      app.add_subcommand("model", "Build and look at a speaker's 3D articulatory shape model");
  model->require_subcommand(1);

  auto build = std::make_shared<BuildArgs>();
  auto* b = model->add_subcommand(
      "build", "Build the shape model from a recording session (thesis chapter 1)");
  b->add_option("SESSION", build->session,
                "Session folder (plavis speaker synth, or a lab's labels)")
      ->required();
  b->add_option("--out", build->out, "Model folder to write")->required();
  b->add_option("--reference", build->reference, "Viseme defining the skull frame (default: rest)");
  b->add_option("--dlt", build->dlt,
                "Calibration: thesis (eq. 1.6, P34 = 1) or normalised (Hartley)")
      ->capture_default_str();
  b->add_flag("--no-refine", build->no_refine, "Skip the non-linear refinement of the calibration");
  b->add_flag("--json", build->json, "Print build-report.json to stdout");
  b->add_flag("--quiet", build->quiet, "No progress bar");
  b->callback([build] { RunBuild(*build); });

  auto show = std::make_shared<ShowArgs>();
  auto* s = model->add_subcommand("show",
                                  "Draw the nomogram of one parameter (thesis fig. 1.8) as a PNG");
  s->add_option("MODEL", show->model, "Model folder")->required();
  s->add_option("--param", show->param, "jaw1, lips1, lips2, lips3, lips4, jaw2 or lar1")
      ->capture_default_str();
  s->add_option("--sigma", show->sigma, "Amplitude in standard deviations")->capture_default_str();
  s->add_option("--out", show->out, "PNG file to write")->required();
  s->callback([show] { RunShow(*show); });
}

}  // namespace plavis::cli
