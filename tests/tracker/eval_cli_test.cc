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

// Values derived in closed form from the hand model, computed in double and printed in shortest
// round-trip JSON: double rounding only.
constexpr double kDoubleRounding_mm = 1e-12;
// The speaker's target mouth width at rest is "about 50 mm" (docs/SPEAKER.md): 10 %.
constexpr double kMouthWidthTolerance_mm = 5;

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
  EXPECT_NEAR(j["tracks"]["jaw"]["rms_mm"]["median"].get<double>(), std::sqrt(25.0 / 32),
              kDoubleRounding_mm);
  EXPECT_NEAR(j["tracks"]["jaw"]["lip_mm"]["B"].get<double>(), 1, kDoubleRounding_mm);
  EXPECT_DOUBLE_EQ(j["tracks"]["jaw"]["evals_per_frame"]["mean"].get<double>(), 109.5);
  // The modelling error comes from the truth's cost column (0.4 on every frame).
  EXPECT_NEAR(j["modelling"]["rms_mm"]["median"].get<double>(), 0.4, kDoubleRounding_mm);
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
                     "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n1.5\n1.7\n<exists>"
                     "\n1\n\"IntervalTier\"\n\"phones\"\n1.5\n1.7\n1\n1.5\n1.7\n\"a\"\n");
  r = run("evaluate --truth " + Path("truth.tsv") + " --model " + Path("M") + " --track jaw=" +
          Path("jaw.tsv") + " --labels " + Path("x.TextGrid") + " --out " + Path("out"));
  EXPECT_EQ(r.exit_code, 2);
  // Labels from 1.5 s: the video's first 1.5 s are unlabelled, more than the 1 s allowed.
  EXPECT_NE(r.err.find("x.TextGrid: the labels of tier 'phones' cover 1.500-1.700 s, but the "
                       "video runs from 0.000 to 0.380 s (at most 1 s"),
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

namespace plavis::tracker {
namespace {

// End to end on the virtual speaker (about 9 s): a take of [aba] recorded with a model built
// from the studio, its ground truth evaluated as a track against itself with the take's own
// labels, whose tier covers the speech only (the take films 0.25 s of silence before and
// after it: accepted as unlabelled silence).
TEST(EvaluateCommandOnATake, AcceptsTheTakesLabelsAndMeasuresTheWorldsLips) {
  testing::TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(testing::RunPlavis("speaker synth --out " + d + "/S --quiet").exit_code, 0);
  ASSERT_EQ(testing::RunPlavis("model build " + d + "/S --out " + d + "/M --quiet").exit_code, 0);
  ASSERT_EQ(testing::RunPlavis("speaker record aba --model " + d + "/M --out " + d + "/T --quiet")
                .exit_code,
            0);
  const auto r = testing::RunPlavis("evaluate --truth " + d + "/T/ground_truth.tsv --model " + d +
                                    "/M --track self=" + d + "/T/ground_truth.tsv --labels " + d +
                                    "/T/speech.TextGrid --out " + d + "/E --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const core::Json e = core::Json::parse(r.out);
  EXPECT_EQ(e["tracks"]["self"]["rms_mm"]["max"].get<double>(), 0);
  EXPECT_EQ(e["model"]["lip_landmarks"]["corner_right"], "lip_outer_00");  // corpora/speaker
  EXPECT_EQ(e["model"]["lip_landmarks"]["inner_upper"], "lip_inner_03");
  EXPECT_EQ(e["model"]["lip_landmarks"]["inner_lower"], "lip_inner_09");
  const core::Json& phones = e["labels"]["phones"];
  ASSERT_EQ(phones.size(), 3u);  // a b a
  const core::Json& lips = e["truth"]["per_frame"];
  // docs/SPEAKER.md ("The speaker's targets"): mouth width about 50 mm at rest (the take starts at
  // rest), opening about 20 mm on [a] (the world: 18.2 mm, TRAJECTORIES.md) and 0 for [b] (the
  // world's lips touch; the model's worst viseme error is 0.81 mm RMS and B′ is the difference of
  // two points).
  EXPECT_NEAR(lips["A"][0].get<double>(), 50, kMouthWidthTolerance_mm);
  EXPECT_GT(lips["B"][phones[0]["frame"].get<int>()].get<double>(), 12);
  EXPECT_LT(lips["B"][phones[1]["frame"].get<int>()].get<double>(), 2);
  EXPECT_GT(e["neutral"]["rms_mm"]["median"].get<double>(), 1);
}

}  // namespace
}  // namespace plavis::tracker
