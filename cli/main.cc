// plavis: a table of subcommands. Errors are caught once here and turned into a message on
// stderr and a non-zero exit code (STYLE.md 5).
//
// Built three ways (cli/CMakeLists.txt): plavis-suite, every command; the analysis-only build's
// plavis (PLAVIS_CLI_ANALYSIS_ONLY); and the whole build's plavis (PLAVIS_CLI_FRONT), which runs
// the analyze commands itself and hands any other command line to plavis-suite, so that an
// analysis does not pay for loading the libraries of the rest of the suite.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#ifdef PLAVIS_CLI_FRONT
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string_view>
#endif

#include "cli/command.h"
#include "core/error.h"
#include "plavis_version.h"

#ifdef PLAVIS_CLI_FRONT
namespace {

/// plavis-suite: beside this executable (the build tree), else PLAVIS_SUITE_FROM_BIN from its
/// folder (an installation). Empty when this executable's own path is unknown.
std::filesystem::path SuitePath() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path beside = self.parent_path() / "plavis-suite";
  if (fs::exists(beside, ec)) return beside;
  return (self.parent_path() / PLAVIS_SUITE_FROM_BIN / "plavis-suite").lexically_normal();
}

/// Replaces this process by plavis-suite with the same arguments and environment; returns (1,
/// with a message) only when it cannot be run.
int RunSuite(char** argv) {
  const std::filesystem::path suite = SuitePath();
  if (!suite.empty()) ::execv(suite.c_str(), argv);
  const int error = errno;
  std::fprintf(stderr,
               "plavis: error: cannot run %s (%s): the commands other than analyze are in that "
               "executable of the build (cli/CMakeLists.txt)\n",
               suite.empty() ? "plavis-suite" : suite.c_str(),
               suite.empty() ? "the path of this executable is unknown" : std::strerror(error));
  return 1;
}

}  // namespace
#endif

int main(int argc, char** argv) {
#ifdef PLAVIS_CLI_FRONT
  if (argc < 2 || std::string_view(argv[1]) != "analyze") return RunSuite(argv);
#endif
  CLI::App app{"plavis " PLAVIS_VERSION
               " — audiovisual speech perception research: speaker models, stimuli, "
               "experiments and the statistics of their response logs."};
  app.name("plavis");
  app.set_version_flag("--version", "plavis " PLAVIS_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  // The subcommand table, one entry per module, in layer order.
  plavis::cli::AddAnalyzeCommands(app);
#if !defined(PLAVIS_CLI_ANALYSIS_ONLY) && !defined(PLAVIS_CLI_FRONT)
  plavis::cli::AddModelCommands(app);
  plavis::cli::AddAppearanceCommands(app);
  plavis::cli::AddSpeakerCommands(app);
  plavis::cli::AddStimuliCommands(app);
  plavis::cli::AddTrackCommand(app);
  plavis::cli::AddEvaluateCommand(app);
  plavis::cli::AddTrackingCommands(app);
  plavis::cli::AddExperimentCommands(app);
  plavis::cli::AddSimulateCommand(app);
#elif defined(PLAVIS_CLI_ANALYSIS_ONLY)
  app.footer(
      "This is the analysis-only build of plavis (cmake -DPLAVIS_ANALYSIS_ONLY=ON): "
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
#if !defined(PLAVIS_CLI_ANALYSIS_ONLY) && !defined(PLAVIS_CLI_FRONT)
    plavis::cli::ApplyEnvironment();
#endif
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
