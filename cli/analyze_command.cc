// `plavis analyze ...` subcommands.
#include "cli/command.h"

namespace plavis::cli {

void AddAnalyzeCommands(CLI::App& app) {
  auto* analyze =
      app.add_subcommand("analyze", "Statistics of confusion matrices and response logs");
  analyze->require_subcommand(1);
}

}  // namespace plavis::cli
