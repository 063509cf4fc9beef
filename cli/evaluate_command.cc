// `plavis evaluate`: the objective evaluation of tracked trajectories against a ground truth
// (thesis chapter 4; tracker/eval/evaluate_files.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/command.h"
#include "tracker/eval/evaluate_files.h"

namespace plavis::cli {
namespace {

struct EvaluateArgs {
  std::string truth;
  std::string model;
  std::vector<std::string> tracks;
  std::string labels;
  std::string out;
  std::string tier = "phones";
  bool json = false;
};

void RunEvaluate(const EvaluateArgs& args) {
  tracker::EvaluateRequest request;
  request.truth = args.truth;
  request.model = args.model;
  for (const auto& t : args.tracks) request.tracks.push_back(tracker::ParseTrackArgument(t));
  if (!args.labels.empty()) request.labels = args.labels;
  request.out = args.out;
  request.options.centres.tier = args.tier;
  const core::Json e = tracker::RunEvaluation(request);
  for (const auto& [name, t] : e["tracks"].items()) {
    const auto& rms = t["rms_mm"];
    std::fprintf(stderr,
                 "%s: %d frames, 3D RMS median %.3f mm (p90 %.3f, max %.3f), lips |A'| %.2f "
                 "|B'| %.2f |Pi| %.2f |Ps| %.2f mm\n",
                 name.c_str(), t["frames"].get<int>(), rms["median"].get<double>(),
                 rms["p90"].get<double>(), rms["max"].get<double>(), t["lip_mm"]["A"].get<double>(),
                 t["lip_mm"]["B"].get<double>(), t["lip_mm"]["Pi"].get<double>(),
                 t["lip_mm"]["Ps"].get<double>());
  }
  std::fprintf(stderr, "wrote %s/evaluation.json and evaluation.html\n", args.out.c_str());
  if (args.json) std::cout << e.dump(2) << "\n";
}

}  // namespace

void AddEvaluateCommand(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  auto* e = app.add_subcommand(
      "evaluate",
      "Evaluate tracked trajectories against a ground truth: 3D RMS error, lip descriptors, "
      "acoustic centres, geometric confusion trees (thesis chapter 4)");
  e->add_option("--truth", args->truth, "Ground-truth trajectory TSV (e.g. TAKE/ground_truth.tsv)")
      ->required();
  e->add_option("--model", args->model, "Model folder (plavis model build)")->required();
  e->add_option("--track", args->tracks, "NAME=TRAJECTORY.tsv, repeatable (plavis track)")
      ->required()
      ->take_all();
  e->add_option("--labels", args->labels,
                "Praat TextGrid of the phonemes (e.g. TAKE/speech.TextGrid): sample at the "
                "acoustic centres and draw the confusion trees");
  e->add_option("--tier", args->tier, "Tier of phoneme labels in --labels")->capture_default_str();
  e->add_option("--out", args->out, "Folder to write evaluation.json and evaluation.html")
      ->required();
  e->add_flag("--json", args->json, "Print evaluation.json to stdout");
  e->callback([args] { RunEvaluate(*args); });
}

}  // namespace plavis::cli
