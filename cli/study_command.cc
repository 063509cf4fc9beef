// `plavis tracking study`: the thesis's chapter 4 on the virtual speaker (corpora/study).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/search_options.h"
#include "core/json.h"
#include "core/text.h"
#include "corpora/study/optimiser_study.h"
#include "corpora/study/robustness.h"
#include "corpora/study/tracking_study.h"

namespace plavis::cli {
namespace {

struct StudyArgs {
  std::string out, model, session;
  std::string looks = "beads,teleconference";
  std::string kinds = "tex_lin,tex_cst,la_lin,la_cst";
  std::string sentences = "10";
  int threads = 2;
  bool quick = false;
  bool json = false;
  bool quiet = false;
  SearchArgs search;
};

/// A number of study.json, NaN where it is null (no finite value).
double Number(const core::Json& v) { return v.is_number() ? v.get<double>() : NAN; }

/// One line per look and kind: the medians the thesis's figures give.
void PrintSummary(const core::Json& study) {
  for (const auto& [look, s] : study["sentences"].items()) {
    for (const auto& [kind, t] : s["tracks"].items()) {
      const core::Json& v = study["visemes"][look]["known_pose"]["tracks"][kind]["rms_mm"];
      std::fprintf(stderr,
                   "%s %s: visemes median %.2f mm; sentences median %.2f mm (centres %.2f), "
                   "%.0f evaluations per frame, %.1f frames/s\n",
                   look.c_str(), kind.c_str(), Number(v["median"]),
                   Number(t["frames"]["rms_mm"]["median"]),
                   Number(t["centres"]["rms_mm"]["median"]), Number(t["evals_per_frame"]["mean"]),
                   Number(t["frames_per_second"]));
    }
  }
}

/// The options of `tracking study` and `tracking optimisers`, which share their command line.
template <typename Options>
Options ParseStudyArgs(const StudyArgs& args) {
  Options o;
  o.out = args.out;
  o.model = args.model;
  o.session = args.session;
  o.looks = study::ParseLooks(args.looks);
  o.kinds = study::ParseKinds(args.kinds);
  o.sentences = study::ParseSentenceCount(args.sentences);
  o.threads = args.threads;
  o.quick = args.quick;
  o.quiet = args.quiet;
  return o;
}

void RunStudy(const StudyArgs& args) {
  auto o = ParseStudyArgs<study::StudyOptions>(args);
  o.search = ParseSearchArgs(args.search);
  const core::Json study = study::RunTrackingStudy(o);
  PrintSummary(study);
  if (args.json) std::cout << study.dump(2) << "\n";
}

struct RobustnessArgs {
  std::string out, model;
  std::string looks = "beads";
  std::string kinds = "tex_lin,tex_cst,la_lin,la_cst";
  std::string sentences = "2";
  std::string noise = "0,2,4,8,16", gains = "0.6,0.8,1,1.2,1.4", head = "0,1,2,4";
  std::string normalisation =
      tracker::TextureNormalisationName(study::RobustnessOptions{}.texture_normalisation);
  study::RobustnessOptions options;
  SearchArgs search;
  bool json = false;
};

/// One line per look, factor and kind: the median error at each level.
void PrintCurves(const core::Json& r) {
  for (const auto& [look, l] : r["looks"].items()) {
    for (const auto& [factor, f] : l["factors"].items()) {
      for (const auto& [kind, c] : f["kinds"].items()) {
        std::string line = look + " " + factor + " " + kind + ":";
        for (std::size_t i = 0; i < f["levels"].size(); ++i) {
          line += core::Format(" %g → %.2f mm", f["levels"][i].get<double>(),
                               Number(c["median_mm"][i]));
        }
        std::fprintf(stderr, "%s\n", line.c_str());
      }
    }
  }
}

void RunRobustnessCommand(RobustnessArgs& args) {
  study::RobustnessOptions& o = args.options;
  o.out = args.out;
  o.model = args.model;
  o.looks = study::ParseLooks(args.looks);
  o.kinds = study::ParseKinds(args.kinds);
  o.sentences = study::ParseSentenceCount(args.sentences);
  o.noise_sigmas = study::ParseLevels(args.noise, "--noise-sigmas");
  o.gains = study::ParseLevels(args.gains, "--gains");
  o.head_motion_mm = study::ParseLevels(args.head, "--head-motion-mm");
  o.search = ParseSearchArgs(args.search);
  o.texture_normalisation =
      tracker::ParseTextureNormalisation(args.normalisation, "--texture-normalisation");
  const core::Json r = study::RunRobustness(o);
  PrintCurves(r);
  if (args.json) std::cout << r.dump(2) << "\n";
}

void AddRobustnessCommand(CLI::App& tracking) {
  auto args = std::make_shared<RobustnessArgs>();
  study::RobustnessOptions& o = args->options;
  auto* r = tracking.add_subcommand(
      "robustness",
      "The tracker's error against camera noise, a global illumination change and head motion: "
      "the same sentences tracked at a ladder of each, for each appearance model");
  r->add_option("--model", args->model,
                "Model folder with the appearance models of the looks and kinds (plavis "
                "appearance build)")
      ->required();
  r->add_option("--out", args->out,
                "Folder to write (robustness.json, robustness.tsv, index.html, figures/, takes/)")
      ->required();
  r->add_option("--looks", args->looks, "Comma-separated looks: beads, teleconference")
      ->capture_default_str();
  r->add_option("--kinds", args->kinds, "Comma-separated appearance models")->capture_default_str();
  r->add_option("--sentences", args->sentences,
                "The first N of the thesis's 77 sentences (1-77), or all")
      ->capture_default_str();
  r->add_option("--noise-sigmas", args->noise,
                "Camera noise ladder: σ of the Gaussian noise per channel, grey levels (0-128; 0 "
                "is always included)")
      ->capture_default_str();
  r->add_option("--gains", args->gains,
                "Illumination ladder: gains applied to every channel (> 0, ≤ 10; 1 is always "
                "included)")
      ->capture_default_str();
  r->add_option("--head-motion-mm", args->head,
                "Head-motion ladder: σ of each head translation over a take, mm (0-20; 0 is "
                "always included)")
      ->capture_default_str();
  r->add_option("--head-motion-deg-per-mm", o.head_motion_deg_per_mm,
                "σ of each head rotation angle (°) per mm of --head-motion-mm")
      ->capture_default_str();
  r->add_option("--seed", o.seed, "Seed of the camera noise")->capture_default_str();
  r->add_option("--texture-normalisation", args->normalisation,
                "Texture models: face (one mean intensity over the face) or texel (each texel by "
                "its own, the thesis's), as plavis track")
      ->capture_default_str();
  r->add_option("--threads", o.threads, "Worker threads")->capture_default_str();
  r->add_flag("--quick", o.quick,
              "1 sentence, the first look, each ladder reduced to its reference and its farthest "
              "level (tests)");
  AddSearchOptions(r, &args->search);
  r->add_flag("--json", args->json, "Print robustness.json on stdout");
  r->add_flag("--quiet", o.quiet, "No progress on stderr");
  r->callback([args] { RunRobustnessCommand(*args); });
}

/// The study's table (optimisers.tsv) and verdict on stderr.
void RunOptimisers(const StudyArgs& args) {
  auto o = ParseStudyArgs<study::OptimiserStudyOptions>(args);
  o.search = ParseSearchArgs(args.search);
  const core::Json study = study::RunOptimiserStudy(o);
  std::fputs(study::OptimiserTable(study["comparison"]).c_str(), stderr);
  const core::Json& v = study["comparison"]["verdict"];
  std::fprintf(stderr, "winner: %s (default %s%s)\n", v["winner"].get<std::string>().c_str(),
               v["default"].get<std::string>().c_str(),
               v["default_kept"].get<bool>() ? ", kept" : ", NOT the winner");
  if (args.json) std::cout << study.dump(2) << "\n";
}

void AddOptimisersCommand(CLI::App* tracking) {
  auto args = std::make_shared<StudyArgs>();
  args->kinds = "la_lin,la_cst";  // the models both optimisers fit
  auto* s = tracking->add_subcommand(
      "optimisers",
      "The optimiser study: the tracking study's held-out visemes and sentences tracked with "
      "Nelder-Mead and Levenberg-Marquardt, compared in evaluations, time and accuracy");
  s->add_option("--out", args->out, "Study folder to write (optimisers.json, .tsv, .svg, ...)")
      ->required();
  s->add_option("--model", args->model, "Model folder; with --session (default: film and build)");
  s->add_option("--session", args->session, "Session folder the model was built from");
  s->add_option("--looks", args->looks, "Comma-separated looks: beads, teleconference")
      ->capture_default_str();
  s->add_option("--kinds", args->kinds,
                "Comma-separated appearance models (texture models: Nelder-Mead only)")
      ->capture_default_str();
  s->add_option("--sentences", args->sentences, "The first N of the 77 sentences, or all")
      ->capture_default_str();
  s->add_option("--threads", args->threads, "Worker threads")->capture_default_str();
  s->add_flag("--quick", args->quick, "2 sentences, the first look only (tests)");
  AddSearchOptions(s, &args->search);
  s->add_flag("--json", args->json, "Print optimisers.json on stdout");
  s->add_flag("--quiet", args->quiet, "No progress on stderr");
  s->callback([args] { RunOptimisers(*args); });
}

}  // namespace

void AddTrackingCommands(CLI::App& app) {
  auto* tracking = app.add_subcommand("tracking", "Studies of the tracker (thesis chapter 4)");
  tracking->require_subcommand(1);
  auto args = std::make_shared<StudyArgs>();
  auto* s = tracking->add_subcommand(
      "study",
      "Thesis chapter 4 on the virtual speaker: held-out visemes and sentences × the appearance "
      "models × the looks, tracked, evaluated and set beside the thesis's figures");
  s->add_option("--out", args->out, "Study folder to write (study.json, study.html, ...)")
      ->required();
  s->add_option("--model", args->model,
                "Model folder (plavis model build); with --session. Default: film the default "
                "session and build the model into --out");
  s->add_option("--session", args->session,
                "Session folder the model was built from (plavis speaker synth); with --model");
  s->add_option("--looks", args->looks, "Comma-separated looks: beads, teleconference")
      ->capture_default_str();
  s->add_option("--kinds", args->kinds, "Comma-separated appearance models")->capture_default_str();
  s->add_option("--sentences", args->sentences,
                "The first N of the thesis's 77 sentences (1-77), or all")
      ->capture_default_str();
  s->add_option("--threads", args->threads, "Worker threads (over sentences and kinds)")
      ->capture_default_str();
  s->add_flag("--quick", args->quick, "2 sentences, the first look only (tests, demo)");
  AddSearchOptions(s, &args->search);
  s->add_flag("--json", args->json, "Print study.json on stdout");
  s->add_flag("--quiet", args->quiet, "No progress on stderr");
  s->callback([args] { RunStudy(*args); });
  AddRobustnessCommand(*tracking);
  AddOptimisersCommand(tracking);
}

}  // namespace plavis::cli
