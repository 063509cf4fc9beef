#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace plavis {
namespace {

TEST(Cli, PrintsVersion) {
  const auto r = testing::RunPlavis("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, "plavis 0.1.0\n");
}

TEST(Cli, UnknownSubcommandFails) {
  const auto r = testing::RunPlavis("frobnicate");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace plavis
