// End-to-end tests of `plavis evaluate` (cli/evaluate_command.cc): files written by the
// project's own writers for the hand-made model (eval_hand_model.h), the printed JSON, the
// page, and the errors (exit 2, the file named, nothing written).

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/json.h"
#include "tests/test_util.h"
#include "tests/tracker/eval_hand_model.h"
#include "tracker/model/trajectory.h"

namespace plavis::tracker {
namespace {

using eval_testing::HandModel;

Trajectory Frames(int n, double jaw_offset) {
  Trajectory t;
  t.parameters = {"jaw1", "lips1"};
  for (int k = 0; k < n; ++k) {
    TrajectoryFrame f;
    f.time_s = k / 50.0;
    f.frame = k;
    f.alpha = Eigen::Vector2d(0.1 * k + jaw_offset, 0.05 * k);
    f.cost = 0.4;
    f.evals = 100 + k;
    t.frames.push_back(f);
  }
  return t;
}

class EvaluateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    SaveShapeModel(HandModel(), dir_ / "M");
    WriteTrajectory(Frames(20, 0), dir_ / "truth.tsv");
    WriteTrajectory(Frames(20, 0.5), dir_ / "jaw.tsv");
    WriteTrajectory(Frames(19, 0.5), dir_ / "short.tsv");
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  testing::TempDir dir_;
};

TEST_F(EvaluateCommand, WritesTheFolderAndPrintsTheJson) {
  const auto r =
      testing::RunPlavis("evaluate --truth " + Path("truth.tsv") + " --model " + Path("M") +
                         " --track jaw=" + Path("jaw.tsv") + " --out " + Path("out") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const core::Json j = core::Json::parse(r.out);
  // Δα = (0.5, 0) on every frame: √(25/32) mm (eval_hand_model.h).
  EXPECT_NEAR(j["tracks"]["jaw"]["rms_mm"]["median"].get<double>(), std::sqrt(25.0 / 32), 1e-12);
  EXPECT_NEAR(j["tracks"]["jaw"]["lip_mm"]["B"].get<double>(), 1, 1e-12);
  EXPECT_DOUBLE_EQ(j["tracks"]["jaw"]["evals_per_frame"]["mean"].get<double>(), 109.5);
  // The modelling error comes from the truth's cost column (0.4 on every frame).
  EXPECT_NEAR(j["modelling"]["rms_mm"]["median"].get<double>(), 0.4, 1e-12);
  EXPECT_NE(r.err.find("jaw: 20 frames, 3D RMS median 0.884 mm"), std::string::npos) << r.err;
  const std::string html = [&] {
    std::ifstream in(dir_ / "out" / "evaluation.html");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / "evaluation.json"));
}

TEST_F(EvaluateCommand, RejectsMismatchesNamingTheFilesAndWritesNothing) {
  auto run = [&](const std::string& args) { return testing::RunPlavis(args); };
  auto r = run("evaluate --truth " + Path("truth.tsv") + " --model " + Path("M") +
               " --track short=" + Path("short.tsv") + " --out " + Path("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("short.tsv: 19 frames, but the truth " + Path("truth.tsv") + " has 20"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
  r = run("evaluate --truth " + Path("truth.tsv") + " --model " + Path("nothing") +
          " --track jaw=" + Path("jaw.tsv") + " --out " + Path("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(Path("nothing") + ": no such model folder"), std::string::npos) << r.err;
  testing::WriteText(dir_ / "x.TextGrid",
                     "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n0.2\n<exists>"
                     "\n1\n\"IntervalTier\"\n\"phones\"\n0\n0.2\n1\n0\n0.2\n\"a\"\n");
  r = run("evaluate --truth " + Path("truth.tsv") + " --model " + Path("M") + " --track jaw=" +
          Path("jaw.tsv") + " --labels " + Path("x.TextGrid") + " --out " + Path("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("x.TextGrid: the labels of tier 'phones' cover 0.000-0.200 s, but the "
                       "video runs from 0.000 to 0.380 s (beyond"),
            std::string::npos)
      << r.err;
  r = run("evaluate --truth " + Path("truth.tsv") + " --model " + Path("M") + " --track jaw" +
          " --out " + Path("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("expected NAME=TRAJECTORY.tsv"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
}

}  // namespace
}  // namespace plavis::tracker
