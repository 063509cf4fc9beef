// The whole build's plavis runs the analyze commands itself, without loading the libraries of
// the rest of the suite, and hands every other command line to plavis-suite (cli/main.cc).
// What the dynamic loader loaded is read from its own log (LD_DEBUG=libs).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/test_util.h"

namespace plavis {
namespace {

namespace fs = std::filesystem;

/// Runs `plavis <args>` with the loader's log of every process in `dir`/ld.PID; returns the
/// result and, in `log`, those files' text (the shell's and plavis's).
testing::CommandResult RunLogged(const std::string& args, const fs::path& dir, std::string* log) {
  const std::string prefix = (dir / "ld").string();
  ::setenv("LD_DEBUG", "libs", 1);
  ::setenv("LD_DEBUG_OUTPUT", prefix.c_str(), 1);
  const testing::CommandResult r = testing::RunPlavis(args);
  ::unsetenv("LD_DEBUG");
  ::unsetenv("LD_DEBUG_OUTPUT");
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename().string().rfind("ld.", 0) != 0) continue;
    std::ifstream in(entry.path());
    std::ostringstream text;
    text << in.rdbuf();
    *log += text.str();
  }
  return r;
}

TEST(CliFront, AnalyzeLoadsNoLibraryOfTheRestOfTheSuite) {
  testing::TempDir dir;
  std::string log;
  const auto r = RunLogged(
      "analyze counts '" + testing::TestData("thesis/thesis-table5.3-plf.tsv").string() + "'",
      dir.path(), &log);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("identification rate"), std::string::npos) << r.out;
  // The log is plavis's: the shell does not link the C++ library.
  EXPECT_NE(log.find("libstdc++.so"), std::string::npos) << log;
  for (const char* library : {"libopencv_core", "libavcodec", "libgdal", "libOSMesa", "libsqlite3",
                              "libespeak-ng", "libsndfile"}) {
    EXPECT_EQ(log.find(library), std::string::npos) << library << " loaded by plavis analyze";
  }
}

TEST(CliFront, OtherCommandsRunInTheSuite) {
  testing::TempDir dir;
  std::string log;
  const auto r = RunLogged("--version", dir.path(), &log);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "plavis 0.1.0\n");
  EXPECT_NE(log.find("libopencv_core"), std::string::npos) << "plavis-suite did not run";
  const auto help = testing::RunPlavis("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* command : {"analyze", "track", "serve", "stimuli"}) {
    EXPECT_NE(help.out.find(command), std::string::npos) << command << " missing:\n" << help.out;
  }
}

TEST(CliFront, MissingSuiteIsAClearError) {
  testing::TempDir dir;
  const char* bin = std::getenv("PLAVIS_BIN");
  const fs::path alone = dir / "plavis";
  fs::copy_file(bin != nullptr ? bin : PLAVIS_BIN_PATH, alone);
  const std::string command = "'" + alone.string() + "' track video.mp4 >'" +
                              (dir / "out").string() + "' 2>'" + (dir / "err").string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream in(dir / "err");
  std::ostringstream err;
  err << in.rdbuf();
  EXPECT_NE(err.str().find("plavis-suite (No such file or directory)"), std::string::npos)
      << err.str();
}

}  // namespace
}  // namespace plavis
