// InitExperiment (`plavis experiment init`) on a stimulus set written by hand: the design it
// writes, read back as JSON, and its refusals.
#include "experiment/design/experiment_init.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_output.h"
#include "core/error.h"
#include "tests/experiment/small_experiment.h"
#include "tests/test_util.h"

namespace plavis::experiment {
namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::TempDir;
using testing::WriteText;

/// A set of two mp4 stimuli per condition (plf, nil, natural: the manifest's order), with the
/// cross-fade "xfade.mp4" unless `crossfade` is false.
fs::path WriteSet(const fs::path& root, bool crossfade = true) {
  const Json files =
      testing::WriteSmallSetFiles(root, {"plf", "nil", "natural"}, {"b", "d"}, -6, "x");
  Json manifest = {{"files", files}};
  if (crossfade) {
    WriteText(root / "xfade.mp4", "x");
    manifest["crossfade"] = {{"mp4", {{"file", "xfade.mp4"}}}};
  }
  WriteText(root / "manifest.json", manifest.dump());
  return root;
}

Json Written(const fs::path& dir) { return Json::parse(core::ReadFile(dir / "experiment.json")); }

TEST(InitExperiment, ExperimentOneOverTheSetWithItsCrossfade) {
  TempDir tmp;
  ExperimentInitOptions o;
  o.dir = tmp / "exp";
  o.stimuli = WriteSet(tmp / "set");
  o.break_every = 12;
  const ExperimentInit init = InitExperiment(o);
  EXPECT_EQ(init.design_path, tmp / "exp" / "experiment.json");
  EXPECT_EQ(init.design.name, "experiment-I");
  EXPECT_EQ(init.set.stimuli.size(), 6u);
  const Json j = Written(o.dir);
  EXPECT_EQ(j["stimulus_set"], "../set");
  EXPECT_EQ(j["order"], "fixed");
  EXPECT_EQ(j["break_every"], 12);
  ASSERT_EQ(j["sessions"].size(), 3u);
  EXPECT_EQ(j["sessions"][0]["name"], "nil");
  EXPECT_FALSE(j["sessions"][0].contains("pre_video"));
  EXPECT_EQ(j["sessions"][2]["name"], "plf");
  EXPECT_EQ(j["sessions"][2]["pre_video"], "xfade.mp4");  // the set's, not the default name

  try {
    InitExperiment(o);
    ADD_FAILURE() << "an existing experiment.json was replaced";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), (tmp / "exp" / "experiment.json").string() +
                                         ": exists already (--force replaces it)");
  }
  o.force = true;
  o.order = "latin_square";
  InitExperiment(o);
  EXPECT_EQ(Written(o.dir)["order"], "latin_square");
}

TEST(InitExperiment, ExperimentTwoMixesEveryConditionOfTheSetByDefault) {
  TempDir tmp;
  ExperimentInitOptions o;
  o.dir = tmp / "exp";
  o.stimuli = WriteSet(tmp / "set", false);
  o.experiment = 2;
  InitExperiment(o);
  Json j = Written(o.dir);
  EXPECT_EQ(j["name"], "experiment-II");
  ASSERT_EQ(j["sessions"].size(), 1u);
  EXPECT_EQ(j["sessions"][0]["conditions"], Json::array({"plf", "nil", "natural"}));
  EXPECT_EQ(j["break_every"], 0);  // the option's, not experiment II's 50
  o.conditions = {"natural", "plf"};
  o.force = true;
  InitExperiment(o);
  EXPECT_EQ(Written(o.dir)["sessions"][0]["conditions"], Json::array({"natural", "plf"}));
}

TEST(InitExperiment, RefusalsLeaveNoFolder) {
  TempDir tmp;
  ExperimentInitOptions o;
  o.dir = tmp / "exp";
  o.stimuli = tmp / "nothing";
  try {
    InitExperiment(o);
    ADD_FAILURE() << "no set, no error";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--stimuli: " + (tmp / "nothing").string() +
                                         " is not a stimulus set (no manifest.json; build one "
                                         "with plavis stimuli build)");
  }
  o.stimuli = WriteSet(tmp / "set");
  o.experiment = 3;
  try {
    InitExperiment(o);
    ADD_FAILURE() << "experiment 3 accepted";
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "--experiment: expected 1 or 2, got 3");
  }
  o.experiment = 1;
  o.order = "random";
  EXPECT_THROW(InitExperiment(o), core::InputError);
  o.order = "fixed";
  o.experiment = 2;
  o.conditions = {"ground_truth"};  // not a condition of the set
  EXPECT_THROW(InitExperiment(o), core::InputError);
  EXPECT_FALSE(fs::exists(tmp / "exp"));
}

}  // namespace
}  // namespace plavis::experiment
