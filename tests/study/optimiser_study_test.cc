// `plavis tracking optimisers` end to end on the embedded virtual speaker (--quick
// --sentences 1 --kinds la_lin: one sentence and the held-out visemes of the beads look, both
// optimisers), its figures checked independently: the 3D RMS errors recomputed from the written
// trajectories and the model's own files, the neutral-posture baseline from the truth alone,
// and Levenberg-Marquardt's evaluation count bounded below by its definition (the start, one
// forward-difference Jacobian of n evaluations, one step).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "core/json.h"
#include "tests/study/study_test_util.h"
#include "tests/test_util.h"

namespace plavis::study {
namespace {

using plavis::testing::kRecomputedFromFiles;

using Json = core::Json;
using testing::RunPlavis;
using testing::TempDir;

const char* kTracks[2] = {"la_lin-nelder-mead", "la_lin-levenberg-marquardt"};

/// The neutral posture's 3D RMS against each truth row (α = 0 against the row's α).
std::vector<double> NeutralRms(const Model& model, const Table& truth, std::size_t rows) {
  std::vector<double> rms;
  const Eigen::VectorXd zero =
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.parameters.size()));
  for (std::size_t r = 0; r < rows; ++r) rms.push_back(Rms(model, zero, Alpha(truth, model, r)));
  return rms;
}

TEST(OptimiserStudy, QuickStudyComparesBothOptimisersOnTheSameMaterial) {
  TempDir tmp;
  const fs::path dir = tmp / "opt";
  const auto r = RunPlavis(
      "tracking optimisers --quick --sentences 1 --kinds la_lin --quiet "
      "--json --out " +
      dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json study = Json::parse(r.out);
  EXPECT_EQ(study, Json::parse(std::ifstream(dir / "optimisers.json")));
  EXPECT_EQ(study["format"], "plavis-optimiser-study-1");
  EXPECT_EQ(study["settings"]["tracks"], (Json{kTracks[0], kTracks[1]}));
  for (const char* f : {"optimisers.tsv", "optimisers.svg", "sentences/beads/01/natural.mp4",
                        "sentences/beads/01/la_lin-nelder-mead.tsv",
                        "sentences/beads/01/la_lin-levenberg-marquardt.tsv",
                        "visemes/beads/known_pose/la_lin-levenberg-marquardt.tsv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;

  // The table: a header and one row per (material, optimiser): sentences and both viseme
  // protocols × 2 optimisers.
  std::ifstream tsv(dir / "optimisers.tsv");
  int lines = 0;
  for (std::string line; std::getline(tsv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 3 * 2);
  ASSERT_EQ(study["comparison"]["rows"].size(), 6u);
  const std::string verdict = study["comparison"]["verdict"]["winner"];
  EXPECT_TRUE(verdict == "nelder-mead" || verdict == "levenberg-marquardt") << verdict;
  ASSERT_EQ(study["comparison"]["cells"].size(), 1u);  // beads × la_lin
  std::ifstream svg_in(dir / "optimisers.svg");
  const std::string svg((std::istreambuf_iterator<char>(svg_in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("time per frame"), std::string::npos);
  EXPECT_NE(svg.find("levenberg-marquardt"), std::string::npos);

  const Model model = ReadModel(dir / "model");
  ASSERT_EQ(model.parameters.size(), 7u);
  // Held-out visemes, pose known: the fits' 3D RMS recomputed from the trajectories against
  // the truth; each optimiser's median is below the neutral posture's (from the truth alone).
  const Table truth = ReadTsv(dir / "visemes/beads/truth.tsv");
  const std::size_t visemes = truth.at("frame").size();
  ASSERT_EQ(visemes, 14u);  // 20 % of the 68 visemes (thesis 4.2.1)
  const double neutral = Median(NeutralRms(model, truth, visemes));
  for (const char* track : kTracks) {
    const fs::path fit = dir / "visemes/beads/known_pose" / (std::string(track) + ".tsv");
    const std::vector<double> rms = PerFrameRms(model, dir / "visemes/beads/truth.tsv", fit);
    EXPECT_LT(Median(rms), neutral) << track;
    EXPECT_NEAR(
        Median(rms),
        study["visemes"]["beads"]["known_pose"]["tracks"][track]["rms_mm"]["median"].get<double>(),
        kRecomputedFromFiles)
        << track;
    // Evaluations per image within the budget N = 1000; Levenberg-Marquardt's at least
    // 1 + 7 + 1 (α alone: the start, a Jacobian of 7, one step).
    const Table t = ReadTsv(fit);
    for (const std::string& e : t.at("evals")) {
      EXPECT_LE(std::stoi(e), 1000) << track;
      if (std::string(track).find("levenberg") != std::string::npos) {
        EXPECT_GE(std::stoi(e), 9) << track;
      }
    }
  }

  // The sentence: per-frame 3D RMS from the trajectories, the median in the table's row; the
  // pose is estimated on every frame (13 parameters: Levenberg-Marquardt spends ≥ 15).
  const fs::path take = dir / "sentences/beads/01";
  const Table gt = ReadTsv(take / "ground_truth.tsv");
  const double neutral_frames = Median(NeutralRms(model, gt, gt.at("frame").size()));
  for (const Json& row : study["comparison"]["rows"]) {
    if (row["material"] != "sentences") continue;
    const std::string track = row["track"];
    const std::vector<double> rms =
        PerFrameRms(model, take / "ground_truth.tsv", take / (track + ".tsv"));
    EXPECT_EQ(row["frames"].get<int>(), static_cast<int>(rms.size()));
    EXPECT_NEAR(Median(rms), row["rms_mm"]["median"].get<double>(), kRecomputedFromFiles) << track;
    EXPECT_NEAR(neutral_frames, row["neutral_rms_mm_median"].get<double>(), kRecomputedFromFiles);
    EXPECT_GT(row["ms_per_frame"].get<double>(), 0);
    if (row["optimiser"] == "levenberg-marquardt") {
      // The table held by name: a range-for over a member of a temporary reads freed memory.
      const auto table = ReadTsv(take / (track + ".tsv"));
      for (const std::string& e : table.at("evals")) EXPECT_GE(std::stoi(e), 15);
    }
  }
}

TEST(OptimiserStudy, RejectsBadInputNamingItAndWritesNothing) {
  TempDir tmp;
  const std::string out = " --out " + (tmp / "o").string();
  const struct {
    std::string args, message;
  } cases[] = {
      {"--kinds la_lin,la", "--kinds"},
      {"--sentences 0", "--sentences: '0'"},
      {"--looks studio", "--looks: 'studio'"},
      {"--threads 0", "--threads"},
      {"--model " + (tmp / "m").string(), "--model and --session"},
  };
  for (const auto& c : cases) {
    const auto r = RunPlavis("tracking optimisers" + out + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(tmp / "o")) << c.args;
  }
}

}  // namespace
}  // namespace plavis::study
