// plavis: one executable, a table of subcommands. Errors are caught once here and turned into a
// message on stderr and a non-zero exit code (STYLE.md 5).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "cli/command.h"
#include "core/error.h"
#include "plavis_version.h"

int main(int argc, char** argv) {
  CLI::App app{"plavis " PLAVIS_VERSION
               " — audiovisual speech perception research: speaker models, stimuli, "
               "experiments and the statistics of their response logs."};
  app.name("plavis");
  app.set_version_flag("--version", "plavis " PLAVIS_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  // The subcommand table, one entry per module, in layer order.
  plavis::cli::AddAnalyzeCommands(app);
#ifndef PLAVIS_CLI_ANALYSIS_ONLY
  plavis::cli::AddModelCommands(app);
  plavis::cli::AddAppearanceCommands(app);
  plavis::cli::AddSpeakerCommands(app);
  plavis::cli::AddStimuliCommands(app);
  plavis::cli::AddTrackCommand(app);
  plavis::cli::AddEvaluateCommand(app);
  plavis::cli::AddTrackingCommands(app);
  plavis::cli::AddExperimentCommands(app);
  plavis::cli::AddSimulateCommand(app);
#else
  app.footer("This is the analysis-only build of plavis (cmake -DPLAVIS_ANALYSIS_ONLY=ON): "
             "only the analyze commands. The whole suite is built by bash run.sh build.");
#endif

  // An unknown first word gets a message that lists the commands (CLI11 would only say that a
  // subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr,
                   "plavis: error: unknown command '%s' (commands: %s; see plavis --help)\n",
                   argv[1], names.c_str());
      return 2;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error exits 2, like an input error.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const plavis::core::InputError& e) {
    std::fprintf(stderr, "plavis: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plavis: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
