#include "experiment/design/experiment_init.h"

#include <algorithm>

#include "core/atomic_output.h"
#include "core/error.h"

namespace plavis::experiment {
namespace {

namespace fs = std::filesystem;
using core::Json;

void CheckInitOptions(const ExperimentInitOptions& options, const fs::path& design_path) {
  if (fs::exists(design_path) && !options.force)
    throw core::InputError(design_path.string() + ": exists already (--force replaces it)");
  if (!fs::is_regular_file(options.stimuli / "manifest.json"))
    throw core::InputError("--stimuli: " + options.stimuli.string() +
                           " is not a stimulus set (no manifest.json; build one with plavis "
                           "stimuli build)");
  if (options.experiment != 1 && options.experiment != 2)
    throw core::InputError("--experiment: expected 1 or 2, got " +
                           std::to_string(options.experiment));
}

/// Every condition of the set, in the manifest's order.
std::vector<std::string> ConditionsOf(const fs::path& stimuli) {
  std::vector<std::string> conditions;
  for (const auto& s : ReadStimulusSet(stimuli, "mp4").stimuli)
    if (std::find(conditions.begin(), conditions.end(), s.condition) == conditions.end())
      conditions.push_back(s.condition);
  return conditions;
}

/// Experiment I or II with the options' set, order and break.
Json DesignJson(const ExperimentInitOptions& options) {
  std::vector<std::string> conditions = options.conditions;
  if (options.experiment == 2 && conditions.empty()) conditions = ConditionsOf(options.stimuli);
  Json design = options.experiment == 1 ? ExperimentOneJson() : ExperimentTwoJson(conditions);
  // The set's path relative to the experiment folder, as the contract stores it.
  design["stimulus_set"] = fs::relative(fs::absolute(options.stimuli), fs::absolute(options.dir))
                               .lexically_normal()
                               .string();
  design["order"] = options.order;
  design["break_every"] = options.break_every;
  return design;
}

}  // namespace

ExperimentInit InitExperiment(const ExperimentInitOptions& options) {
  ExperimentInit init;
  init.design_path = options.dir / "experiment.json";
  const std::string source = init.design_path.string();
  CheckInitOptions(options, init.design_path);
  Json design = DesignJson(options);
  const ExperimentDesign parsed = ParseExperimentDesign(design, source);
  // Read where it was given (dir may not exist yet: it is made only once the design is valid).
  init.set = ReadStimulusSet(options.stimuli, parsed.container);
  // The plf session's pre-video is the set's cross-fade, whatever its name.
  for (auto& s : design["sessions"])
    if (s.contains("pre_video")) {
      if (init.set.crossfade.empty())
        s.erase("pre_video");
      else
        s["pre_video"] = init.set.crossfade;
    }
  init.design = ParseExperimentDesign(design, source);
  CheckDesignAgainstSet(init.design, init.set, source);
  fs::create_directories(options.dir);
  core::WriteFileAtomically(init.design_path, design.dump(2) + "\n");
  return init;
}

}  // namespace plavis::experiment
