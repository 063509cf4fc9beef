// The environment variables the plavis command reads and passes to the libraries
// (cli/environment.cc): a value that is not one of the choices stops the command at once, with
// exit code 2 and a message naming the variable.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "tests/test_util.h"

namespace plavis {
namespace {

TEST(Environment, AnUnknownGlBackendStopsTheCommandNamingTheVariable) {
  ::setenv("PLAVIS_GL", "vulkan", 1);
  const testing::CommandResult r = testing::RunPlavis("speaker synth --out /nonexistent/session");
  ::unsetenv("PLAVIS_GL");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "plavis: error: environment variable PLAVIS_GL='vulkan': expected 'osmesa' or 'egl' "
            "(or unset: EGL, then OSMesa)\n");
}

TEST(Environment, TheAnalyzeCommandsDoNotReadIt) {
  // `plavis analyze` runs in the analyze-only front (no renderer): the variable is not its
  // business, and the thesis's table 5.3 is still analysed (3060 trials per condition).
  ::setenv("PLAVIS_GL", "vulkan", 1);
  const testing::CommandResult r = testing::RunPlavis("analyze tables --json --bootstrap 100");
  ::unsetenv("PLAVIS_GL");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"n\": 3060"), std::string::npos) << r.out.substr(0, 400);
}

}  // namespace
}  // namespace plavis
