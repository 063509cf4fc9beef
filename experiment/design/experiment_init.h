#pragma once
// `plavis experiment init`: an experiment folder's experiment.json written from the thesis's
// experiment I or II over a stimulus set (docs/EXPERIMENT.md "experiment.json", thesis 5.3 and
// 5.5).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "experiment/design/experiment_design.h"

namespace plavis::experiment {

/// The choices of `plavis experiment init` (its options have the same names).
struct ExperimentInitOptions {
  std::filesystem::path dir;      ///< the experiment folder, created when the design is valid
  std::filesystem::path stimuli;  ///< a stimulus set built by plavis stimuli build
  /// 1: sessions nil, natural, plf (ExperimentOneJson); 2: one session mixing `conditions`
  /// (ExperimentTwoJson).
  int experiment = 1;
  /// Experiment II's conditions; empty: every condition of the set, in the manifest's order.
  std::vector<std::string> conditions;
  std::string order = "fixed";  ///< the design's "order" (fixed, latin_square, williams, ...)
  int break_every = 0;          ///< a break every N trials; 0 = none
  bool force = false;           ///< replace an existing experiment.json
};

/// What InitExperiment wrote.
struct ExperimentInit {
  std::filesystem::path design_path;  ///< <dir>/experiment.json
  ExperimentDesign design;            ///< as parsed back from what was written
  StimulusSet set;                    ///< the set it serves
};

/// Writes <dir>/experiment.json (atomically: a temporary file, then renamed): experiment I or
/// II with the set's path relative to `dir`, `order` and `break_every`; the plf session's
/// pre-video is the set's cross-fade, whatever its name (none when the set has none). Throws
/// InputError, before anything is written or `dir` made, when experiment.json exists and
/// `force` is false, `stimuli` has no manifest.json, `experiment` is not 1 or 2, or the design
/// is not valid (ParseExperimentDesign) or does not fit the set (CheckDesignAgainstSet).
ExperimentInit InitExperiment(const ExperimentInitOptions& options);

}  // namespace plavis::experiment
