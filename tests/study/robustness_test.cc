// `plavis tracking robustness --quick` end to end on the embedded virtual speaker (one
// sentence, the beads look, la_lin; ladders reduced to their reference and farthest level),
// checked independently of the curves' code: every point's 3D RMS recomputed from the written
// trajectories and the model's own files (X = X0 + M α); the reference point equal to a plain
// `plavis track` of the same take; the noisy point reproduced by `plavis track --noise-sigma
// --seed` and different from the reference; the head-motion take's ground-truth pose moving and
// the head-at-rest take's not. And bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/json.h"
#include "tests/study/study_test_util.h"
#include "tests/test_util.h"

namespace plavis::study {
namespace {

using plavis::testing::kRecomputedFromFiles;

using Json = core::Json;
using testing::RunPlavis;
using testing::TempDir;

/// R's quantile type 7 of unsorted values.
double Quantile7(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (v.size() - 1) * p;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - lo) * (v[hi] - v[lo]);
}

/// The standard deviation of a column of a TSV table.
double ColumnSd(const Table& t, const std::string& column) {
  double sum = 0, sum2 = 0;
  const auto& values = t.at(column);
  for (const std::string& s : values) {
    const double v = std::stod(s);
    sum += v;
    sum2 += v * v;
  }
  const double n = static_cast<double>(values.size()), mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

class Robustness : public ::testing::Test {
 protected:
  // The material once for the suite (a session filmed, its model and la_lin built: about half a
  // minute on 2 cores).
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const std::string d = dir_->path().string();
    for (const std::string& command : {"speaker synth --quiet --out '" + d + "/S'",
                                       "model build '" + d + "/S' --out '" + d + "/M'",
                                       "appearance build '" + d + "/S' --model '" + d +
                                           "/M' --look beads --kinds la_lin --quiet"}) {
      const auto r = RunPlavis(command);
      ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.err;
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Dir() { return dir_->path(); }
  static TempDir* dir_;
};
TempDir* Robustness::dir_ = nullptr;

TEST_F(Robustness, QuickCurvesAreTheTracksTheyName) {
  const fs::path out = Dir() / "R";
  const auto r = RunPlavis("tracking robustness --quick --quiet --json --kinds la_lin --model '" +
                           (Dir() / "M").string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json doc = Json::parse(std::ifstream(out / "robustness.json"));
  EXPECT_EQ(Json::parse(r.out), doc);
  EXPECT_EQ(doc["format"], "plavis-tracking-robustness-1");
  EXPECT_EQ(doc["settings"]["texture_normalisation"], "face");  // plavis track's default

  // --quick: sentence 1, beads; each default ladder reduced to its reference and its farthest
  // level: σ {0, 16}, gain {0.6, 1}, head motion {0, 4} mm.
  const Json& look = doc["looks"]["beads"];
  EXPECT_EQ(doc["looks"].size(), 1u);
  EXPECT_EQ(look["factors"]["noise_sigma"]["levels"], Json({0, 16}));
  EXPECT_EQ(look["factors"]["gain"]["levels"], Json({0.6, 1}));
  EXPECT_EQ(look["factors"]["head_motion_mm"]["levels"], Json({0, 4}));
  ASSERT_EQ(look["takes"].size(), 2u);
  const fs::path rest = out / look["takes"][0]["folder"].get<std::string>();
  const fs::path moving = out / look["takes"][1]["folder"].get<std::string>();
  EXPECT_EQ(look["takes"][1]["head_motion_mm"], 4);
  const Json take = Json::parse(std::ifstream(rest / "take.json"));
  EXPECT_EQ(take["sentence"], 1);

  // Every point's figures from its trajectory, the take's ground truth and the model's files.
  const Model model = ReadModel(Dir() / "M");
  const auto point = [&](const char* factor, std::size_t i) -> const Json& {
    return look["factors"][factor]["kinds"]["la_lin"]["points"][i];
  };
  const auto recompute = [&](const Json& p, const fs::path& take_dir) {
    const Json& row = p["sentences"][0];
    const std::vector<double> rms =
        PerFrameRms(model, take_dir / "ground_truth.tsv", out / row["track"].get<std::string>());
    EXPECT_EQ(p["frames"].get<std::size_t>(), rms.size());
    EXPECT_NEAR(p["rms_mm"]["median"].get<double>(), Median(rms), kRecomputedFromFiles)
        << row["track"];
    EXPECT_NEAR(p["rms_mm"]["p90"].get<double>(), Quantile7(rms, 0.9), kRecomputedFromFiles)
        << row["track"];
    EXPECT_NEAR(p["rms_mm"]["max"].get<double>(), *std::max_element(rms.begin(), rms.end()),
                kRecomputedFromFiles);
    return Median(rms);
  };
  const double reference = recompute(point("noise_sigma", 0), rest);
  const double noisy = recompute(point("noise_sigma", 1), rest);
  const double dark = recompute(point("gain", 0), rest);
  const double motion = recompute(point("head_motion_mm", 1), moving);
  // The reference is one track shared by the three curves.
  EXPECT_EQ(point("gain", 1)["sentences"][0]["track"],
            point("noise_sigma", 0)["sentences"][0]["track"]);
  EXPECT_EQ(point("head_motion_mm", 0)["sentences"][0]["track"],
            point("noise_sigma", 0)["sentences"][0]["track"]);
  EXPECT_EQ(static_cast<int>(point("noise_sigma", 0)["frames"]), take["frames"].get<int>());

  // σ = 0 is the plain track of the same take: `plavis track` without perturbation gives the same
  // trajectory, hence the same error.
  const std::string track = "track '" + (rest / "natural.mp4").string() + "' --model '" +
                            (Dir() / "M").string() + "' --appearance la_lin --calibration '" +
                            (rest / "calibration").string() + "' --start-time " +
                            take["t0_s"].dump() + " --quiet";
  const auto plain = RunPlavis(track + " --out '" + (Dir() / "plain.tsv").string() + "'");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NEAR(Median(PerFrameRms(model, rest / "ground_truth.tsv", Dir() / "plain.tsv")), reference,
              kRecomputedFromFiles);
  // The noisy track is `plavis track --noise-sigma 16 --seed <the run's seed>`, frame for frame,
  // and it is not the reference track (the noise was applied).
  const auto again =
      RunPlavis(track + " --noise-sigma 16 --seed " + doc["settings"]["seed"].dump() + " --out '" +
                (Dir() / "noisy.tsv").string() + "'");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const Table a = ReadTsv(Dir() / "noisy.tsv"), b = ReadTsv(rest / "la_lin-noise16.tsv"),
              c = ReadTsv(rest / "la_lin.tsv");
  EXPECT_EQ(a.at("jaw1"), b.at("jaw1"));
  EXPECT_EQ(a.at("lips2"), b.at("lips2"));
  EXPECT_NE(b.at("jaw1"), c.at("jaw1"));
  EXPECT_NE(b.at("cost"), c.at("cost"));

  // Each perturbed point is its own track, not the reference's (the curves' values above are
  // recomputed from each). Which of two tracks of one 1.3-s take comes out better is not a
  // property of the tracker: once a perturbation changes the first frame, Nelder-Mead takes
  // other paths, and on this take la_lin with camera noise σ 16 has come out 0.14 mm better
  // than without (with the rigid points, docs/APPEARANCE.md). The trends are the study's, over
  // sentences (docs/TRACKING-STUDY.md "Robustness").
  EXPECT_NE(noisy, reference);
  EXPECT_NE(dark, reference);
  EXPECT_NE(motion, reference);
  // The head moved in the moving take (σ 4 mm per translation: the sum of the three
  // translations' standard deviations over a take is of the order of 3 × 4 mm, below 1.5 times
  // that) and not in the take with the head at rest (the ground truth's pose there only scatters
  // by the inversion, about 0.1 mm per coordinate).
  const Table still = ReadTsv(rest / "ground_truth.tsv"),
              moved = ReadTsv(moving / "ground_truth.tsv");
  const double still_sd = ColumnSd(still, "tx") + ColumnSd(still, "ty") + ColumnSd(still, "tz");
  const double moved_sd = ColumnSd(moved, "tx") + ColumnSd(moved, "ty") + ColumnSd(moved, "tz");
  EXPECT_LT(still_sd, 0.5);
  EXPECT_GT(moved_sd, 5.0);
  EXPECT_LT(moved_sd, 12.0 * 1.5);

  // The table, the curves and the page.
  std::ifstream tsv(out / "robustness.tsv");
  std::string line;
  int rows = 0;
  while (std::getline(tsv, line)) ++rows;
  EXPECT_EQ(rows, 1 + 6);  // header + 3 factors × 2 levels × 1 kind
  std::ifstream html_in(out / "index.html");
  const std::string html((std::istreambuf_iterator<char>(html_in)),
                         std::istreambuf_iterator<char>());
  for (const char* factor : {"noise_sigma", "gain", "head_motion_mm"}) {
    for (const char* stat : {"median", "p90"}) {
      const fs::path svg = out / "figures" / (std::string("beads-") + factor + "-" + stat + ".svg");
      EXPECT_TRUE(fs::exists(svg)) << svg;
    }
  }
  // Each figure inline once (its outer <svg> element carries the namespace).
  const std::string outer = "xmlns=\"http://www.w3.org/2000/svg\"";
  std::size_t svgs = 0;
  for (std::size_t at = html.find(outer); at != std::string::npos; at = html.find(outer, at + 1))
    ++svgs;
  EXPECT_EQ(svgs, 6u);
}

TEST_F(Robustness, BadInputNamesTheOptionAndWritesNothing) {
  const std::string m = "--model '" + (Dir() / "M").string() + "'";
  const std::string out = (Dir() / "bad").string();
  struct Case {
    std::string args, expected;
  };
  for (const Case& c :
       std::vector<Case>{{"--noise-sigmas -1", "--noise-sigmas"},
                         {"--noise-sigmas 2,x", "--noise-sigmas"},
                         {"--gains 0", "--gains"},
                         {"--head-motion-mm 30", "--head-motion-mm"},
                         {"--sentences 78", "--sentences"},
                         {"--threads 0", "--threads"},
                         {"--looks teleconference --kinds la_lin", "plavis appearance build"},
                         {"--kinds tex_lin", "beads/tex_lin"},
                         {"--texture-normalisation global",
                          "--texture-normalisation: 'global', expected texel or face"}}) {
    const auto r =
        RunPlavis("tracking robustness --quick --quiet " + m + " --out '" + out + "' " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << "\n" << r.err;
  }
  const auto no_model = RunPlavis("tracking robustness --quick --model '" + (Dir() / "S").string() +
                                  "' --out '" + out + "'");
  EXPECT_EQ(no_model.exit_code, 2);
  EXPECT_NE(no_model.err.find("model.json"), std::string::npos) << no_model.err;
  // plavis track's perturbation options, refused before anything is read.
  for (const Case& c : std::vector<Case>{{"--noise-sigma -2", "--noise-sigma"},
                                         {"--gain 0", "--gain"},
                                         {"--offset 400", "--offset"}}) {
    const auto r = RunPlavis("track nothing.mp4 " + m + " --calibration nowhere --out '" + out +
                             ".tsv' " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tsv"));
}

}  // namespace
}  // namespace plavis::study
