// The settings of `plavis tracking robustness`: the ladders as run (sorted, without repeats,
// the reference included; --quick keeps the reference and the farthest level), and every bad
// value named.
#include <gtest/gtest.h>

#include "core/error.h"
#include "corpora/study/robustness_options.h"

namespace plavis::study {
namespace {

RobustnessOptions Valid() {
  RobustnessOptions o;
  o.out = "/tmp/r";
  o.model = "/tmp/m";
  return o;
}

std::string ErrorOf(const RobustnessOptions& o) {
  try {
    o.Check();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RobustnessOptions, LaddersAreSortedWithTheirReference) {
  RobustnessOptions o = Valid();
  o.noise_sigmas = {8, 2, 8};
  o.gains = {1.4, 0.6};
  o.head_motion_mm = {3};
  const RobustnessOptions e = o.Effective();
  EXPECT_EQ(e.noise_sigmas, (std::vector<double>{0, 2, 8}));
  EXPECT_EQ(e.gains, (std::vector<double>{0.6, 1, 1.4}));
  EXPECT_EQ(e.head_motion_mm, (std::vector<double>{0, 3}));
  EXPECT_EQ(e.Levels(RobustnessFactor::kGain), e.gains);
  EXPECT_EQ(ReferenceLevel(RobustnessFactor::kGain), 1.0);
  EXPECT_STREQ(RobustnessFactorKey(RobustnessFactor::kHeadMotion), "head_motion_mm");
}

TEST(RobustnessOptions, QuickKeepsTheReferenceAndTheFarthestLevel) {
  RobustnessOptions o = Valid();
  o.quick = true;
  o.looks = {"teleconference", "beads"};
  o.sentences = 10;
  const RobustnessOptions e = o.Effective();  // the defaults: 0 2 4 8 16, 0.6 … 1.4, 0 1 2 4
  EXPECT_EQ(e.noise_sigmas, (std::vector<double>{0, 16}));
  // |0.6 − 1| = |1.4 − 1| = 0.4 (to rounding): the first found, 0.6, is kept.
  EXPECT_EQ(e.gains, (std::vector<double>{0.6, 1}));
  EXPECT_EQ(e.head_motion_mm, (std::vector<double>{0, 4}));
  EXPECT_EQ(e.sentences, 1);
  EXPECT_EQ(e.looks, std::vector<std::string>{"teleconference"});
  o.gains = {0.9, 1.5};
  EXPECT_EQ(o.Effective().gains, (std::vector<double>{1, 1.5}));
}

TEST(RobustnessOptions, BadValuesNameTheOption) {
  EXPECT_EQ(ErrorOf(Valid()), "");
  RobustnessOptions o = Valid();
  o.model.clear();
  EXPECT_NE(ErrorOf(o).find("--model"), std::string::npos);
  o = Valid();
  o.noise_sigmas = {-1};
  EXPECT_NE(ErrorOf(o).find("--noise-sigmas: -1"), std::string::npos) << ErrorOf(o);
  o = Valid();
  o.gains = {0};
  EXPECT_NE(ErrorOf(o).find("--gains: 0"), std::string::npos) << ErrorOf(o);
  o = Valid();
  o.head_motion_mm = {25};
  EXPECT_NE(ErrorOf(o).find("--head-motion-mm: 25"), std::string::npos) << ErrorOf(o);
  o = Valid();
  o.head_motion_deg_per_mm = -1;
  EXPECT_NE(ErrorOf(o).find("--head-motion-deg-per-mm"), std::string::npos);
  o = Valid();
  o.sentences = 0;
  EXPECT_NE(ErrorOf(o).find("--sentences"), std::string::npos);
  o = Valid();
  o.threads = 0;
  EXPECT_NE(ErrorOf(o).find("--threads"), std::string::npos);
  o = Valid();
  o.looks = {"studio"};
  EXPECT_NE(ErrorOf(o).find("--looks: 'studio'"), std::string::npos);
  EXPECT_EQ(ParseLevels("0, 2.5,4", "--noise-sigmas"), (std::vector<double>{0, 2.5, 4}));
  EXPECT_THROW(ParseLevels("0,,4", "--noise-sigmas"), core::InputError);
  try {
    ParseLevels("1,x", "--gains");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--gains: 'x'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace plavis::study
