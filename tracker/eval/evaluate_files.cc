#include "tracker/eval/evaluate_files.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/atomic_output.h"
#include "core/error.h"
#include "corpora/labels/textgrid.h"
#include "tracker/eval/evaluation_report.h"

namespace plavis::tracker {
namespace fs = std::filesystem;
namespace {

ShapeModel LoadModelFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw core::InputError(dir.string() + ": no such model folder (made by plavis model build)");
  }
  if (!fs::exists(dir / "model.json", ec)) {
    throw core::InputError(dir.string() +
                           ": not a model folder (no model.json; made by plavis model build)");
  }
  return LoadShapeModel(dir);
}

/// The truth's per-frame inversion residual, else the model's per-viseme modelling error.
void AddModellingError(const NamedTrajectory& truth, const fs::path& model,
                       EvaluationInput& input) {
  for (const auto& f : truth.trajectory.frames) {
    if (std::isfinite(f.cost)) input.modelling_error_mm.push_back(f.cost);
  }
  if (!input.modelling_error_mm.empty()) {
    input.modelling_source = "the truth's cost column (" + truth.file +
                             "): the RMS residual of the model inverted on each frame's points";
    return;
  }
  std::error_code ec;
  const fs::path report = model / "build-report.json";
  if (!fs::exists(report, ec)) return;
  const core::Json j = core::ParseJson(core::ReadFile(report), report.string());
  if (!j.contains("viseme_rms_mm") || !j["viseme_rms_mm"].is_object()) return;
  for (const auto& [viseme, v] : j["viseme_rms_mm"].items()) {
    if (v.is_number()) input.modelling_error_mm.push_back(v.get<double>());
  }
  input.modelling_source = "the model's error on its training visemes (" + report.string() + ")";
}

void AddLabels(const fs::path& path, const EvaluationOptions& options, EvaluationInput& input) {
  const corpora::TextGrid grid = corpora::ReadTextGrid(path);
  input.labels_file = path.string();
  input.phones =
      SampleAcousticCentres(grid, path.string(), input.truth.trajectory, options.centres);
  for (const auto& i : grid.Find(options.centres.tier)->intervals) {
    input.intervals.push_back({i.xmin, i.xmax, IsSilenceLabel(i.text) ? std::string() : i.text});
  }
}

}  // namespace

std::pair<std::string, fs::path> ParseTrackArgument(std::string_view argument,
                                                    std::string_view option) {
  const auto eq = argument.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == argument.size()) {
    throw core::InputError(std::string(option) + " '" + std::string(argument) +
                           "': expected NAME=TRAJECTORY.tsv (e.g. tex_lin=tex_lin.tsv)");
  }
  return {std::string(argument.substr(0, eq)), fs::path(std::string(argument.substr(eq + 1)))};
}

core::Json RunEvaluation(const EvaluateRequest& request) {
  request.options.Check();
  if (request.tracks.empty()) throw core::InputError("--track: give at least one NAME=TRAJ.tsv");
  std::set<std::string> names;
  for (const auto& [name, file] : request.tracks) {
    if (name == "truth" || name == "neutral" || name == "modelling") {
      throw core::InputError("--track " + name + "=" + file.string() + ": the name '" + name +
                             "' is reserved (the references of the report)");
    }
    if (!names.insert(name).second) {
      throw core::InputError("--track " + name + ": two tracks with this name");
    }
  }
  core::PrepareOutputParent(request.out);
  const ShapeModel model = LoadModelFolder(request.model);
  EvaluationInput input;
  input.model_folder = request.model.string();
  input.truth = {"truth", request.truth.string(),
                 ReadTrajectory(request.truth, model.parameter_names())};
  for (const auto& [name, file] : request.tracks) {
    input.tracks.push_back({name, file.string(), ReadTrajectory(file, model.parameter_names())});
  }
  if (request.labels) AddLabels(*request.labels, request.options, input);
  AddModellingError(input.truth, request.model, input);
  core::Json evaluation = Evaluate(model, input, request.options);
  WriteEvaluationFolder(request.out, evaluation);
  return evaluation;
}

}  // namespace plavis::tracker
