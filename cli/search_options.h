#pragma once
// The search options (tracker::SearchOptions) that `plavis track` and `plavis tracking study`
// share: the start of each frame, the first frame's rigid pre-fit, coarse-to-fine simplex and
// restarts (docs/CLI.md).

#include <CLI/CLI.hpp>
#include <string>

#include "tracker/track/track_video.h"

namespace plavis::cli {

struct SearchArgs {
  std::string prediction = "previous";
  std::string coarse_scales = "none";  ///< "4,2"; "none" (or empty): none
  tracker::SearchOptions options;
};

/// Adds --prediction, --rigid-prefit, --rigid-step-mm, --rigid-step-deg, --coarse-scales,
/// --first-frame-restarts and --restarts to `command`, stored in `args` (which must outlive it).
void AddSearchOptions(CLI::App* command, SearchArgs* args);

/// The options of `args`; throws core::InputError naming the option for a bad value.
tracker::SearchOptions ParseSearchArgs(const SearchArgs& args);

}  // namespace plavis::cli
