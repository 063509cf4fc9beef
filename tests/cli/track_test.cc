// End-to-end tests of `plavis track` as a lab runs it: the virtual speaker filmed, its shape and
// appearance models built, a take recorded with its own calibration, the take's video tracked;
// the error is recomputed here from the written trajectories with the shape model's own
// X = X0 + M α (eq. 1.11), independently of plavis evaluate. And bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/image.h"
#include "tests/test_util.h"

namespace plavis {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// A TSV file as rows of strings (header first).
std::vector<std::vector<std::string>> ReadTsv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> row;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, '\t');) row.push_back(f);
    rows.push_back(row);
  }
  return rows;
}

/// Per frame, the RMS over all model points of X(α_track) − X(α_truth), skull frame (the
/// thesis's 3D error, head motion left out: section 4.2.2.2), from mean.tsv and modes.tsv.
std::vector<double> RmsPerFrame(const fs::path& model, const fs::path& truth,
                                const fs::path& track) {
  const auto modes = ReadTsv(model / "modes.tsv");  // coordinate, then one column per α
  const auto a = ReadTsv(truth), b = ReadTsv(track);
  EXPECT_EQ(a.size(), b.size());
  const int k = static_cast<int>(modes[0].size()) - 1;
  const int coordinates = static_cast<int>(modes.size()) - 1;
  std::vector<double> rms;
  for (std::size_t f = 1; f < std::min(a.size(), b.size()); ++f) {
    double sum = 0;
    for (int c = 0; c < coordinates; ++c) {
      double d = 0;
      for (int j = 0; j < k; ++j)  // α columns follow time_s and frame
        d += std::stod(modes[c + 1][j + 1]) * (std::stod(b[f][2 + j]) - std::stod(a[f][2 + j]));
      sum += d * d;
    }
    rms.push_back(std::sqrt(sum / (coordinates / 3)));
  }
  return rms;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One test (ctest runs every test in a process of its own, and the set-up films a session and
// builds its models: about a minute on 2 cores), in three parts.
class TrackedTake : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const std::string d = dir_->path().string();
    for (const std::string& command :
         {"speaker synth --quiet --out '" + d + "/S'",
          "model build '" + d + "/S' --out '" + d + "/M'",
          "appearance build '" + d + "/S' --model '" + d + "/M' --look beads --quiet",
          "speaker record aba --model '" + d + "/M' --out '" + d + "/T'"}) {
      const auto r = testing::RunPlavis(command);
      ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.err;
    }
  }
  static void TearDownTestSuite() { delete dir_; }

 public:
  static fs::path Dir() { return dir_->path(); }
  static testing::CommandResult Track(const std::string& kind, const std::string& extra = "") {
    const std::string d = Dir().string();
    return testing::RunPlavis("track '" + d + "/T/natural.mp4' --model '" + d +
                              "/M' --appearance " + kind + " --calibration '" + d +
                              "/T/calibration' --start-time -0.25 --quiet --json --out '" + d +
                              "/T/" + kind + ".tsv'" + extra);
  }
  static testing::TempDir* dir_;
};
testing::TempDir* TrackedTake::dir_ = nullptr;

fs::path Dir() { return TrackedTake::Dir(); }
testing::CommandResult Track(const std::string& kind, const std::string& extra = "") {
  return TrackedTake::Track(kind, extra);
}

void TexLinTracksTheTakeWithinAMillimetre() {
  const auto r = Track("tex_lin");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  // The take: 0.25 s + 0.83 s of [aba] + 0.25 s at 50 Hz = 67 frames (take.json).
  std::ifstream take_in(Dir() / "T" / "take.json");
  const json take = json::parse(take_in);
  EXPECT_EQ(j["frames"], take["frames"]);
  EXPECT_GT(j["evals_per_frame"]["median"].get<double>(), 14);  // more than the first simplex
  const auto rows = ReadTsv(Dir() / "T" / "tex_lin.tsv");
  const auto truth = ReadTsv(Dir() / "T" / "ground_truth.tsv");
  ASSERT_EQ(rows.size(), truth.size());
  for (std::size_t f = 1; f < rows.size(); ++f) EXPECT_EQ(rows[f][0], truth[f][0]) << f;  // times
  const auto rms =
      RmsPerFrame(Dir() / "M", Dir() / "T" / "ground_truth.tsv", Dir() / "T" / "tex_lin.tsv");
  const double median = Median(rms);
  EXPECT_LT(median, 1.0) << "tex_lin median 3D RMS";
  EXPECT_LT(*std::max_element(rms.begin(), rms.end()), 3.0) << "no frame lost";
  // The neutral posture (all α = 0) is much further: the track is not the mean face.
  std::vector<double> neutral;
  {
    std::ofstream zero(Dir() / "zero.tsv");
    zero << "time_s\tframe\tjaw1\tlips1\tlips2\tlips3\tlips4\tjaw2\tlar1\ttx\tty\ttz\trx\try\trz\t"
            "cost\tevals\n";
    for (std::size_t f = 1; f < truth.size(); ++f) {
      zero << truth[f][0] << "\t" << truth[f][1];
      for (int c = 2; c < 17; ++c) zero << "\t" << (c < 9 ? "0" : truth[f][c]);
      zero << "\n";
    }
  }
  neutral = RmsPerFrame(Dir() / "M", Dir() / "T" / "ground_truth.tsv", Dir() / "zero.tsv");
  EXPECT_GT(Median(neutral), 2 * median);
  // The thesis's per-texel normalisation, asked for, tracks too (within a millimetre on this
  // beads take) but another track: the face's one mean is the default.
  const fs::path face = Dir() / "T" / "tex_lin-face.tsv";
  fs::copy_file(Dir() / "T" / "tex_lin.tsv", face, fs::copy_options::overwrite_existing);
  const auto texel = Track("tex_lin", " --texture-normalisation texel");
  ASSERT_EQ(texel.exit_code, 0) << texel.err;
  const auto texel_rms =
      RmsPerFrame(Dir() / "M", Dir() / "T" / "ground_truth.tsv", Dir() / "T" / "tex_lin.tsv");
  EXPECT_LT(Median(texel_rms), 1.0) << "tex_lin (per-texel normalisation) median 3D RMS";
  EXPECT_NE(ReadTsv(face), ReadTsv(Dir() / "T" / "tex_lin.tsv"));
}

void LaLinTracksWithTheFixedPoseToo() {
  const auto r = Track("la_lin", " --pose fixed");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rms =
      RmsPerFrame(Dir() / "M", Dir() / "T" / "ground_truth.tsv", Dir() / "T" / "la_lin.tsv");
  EXPECT_LT(Median(rms), 3.0) << "la_lin median 3D RMS";
  // With the pose held after the first frame, every row has the first row's pose.
  const auto rows = ReadTsv(Dir() / "T" / "la_lin.tsv");
  for (std::size_t f = 2; f < rows.size(); ++f)
    for (int c = 9; c < 15; ++c) EXPECT_EQ(rows[f][c], rows[1][c]) << "frame " << f;
}

void LaLinTracksWithLevenbergMarquardt() {
  const std::string d = Dir().string();
  const auto r = testing::RunPlavis(
      "track '" + d + "/T/natural.mp4' --model '" + d + "/M' --appearance la_lin --calibration '" +
      d +
      "/T/calibration' --start-time -0.25 --optimiser levenberg-marquardt --quiet --json "
      "--out '" +
      d + "/T/la_lin_lm.tsv'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["optimiser"], "levenberg-marquardt");
  const auto rms =
      RmsPerFrame(Dir() / "M", Dir() / "T" / "ground_truth.tsv", Dir() / "T" / "la_lin_lm.tsv");
  EXPECT_LT(Median(rms), 3.0) << "la_lin median 3D RMS, Levenberg-Marquardt";
  // 13 parameters per frame: the start, a forward-difference Jacobian of 13, one step at least;
  // the budget N = 1000 at most.
  const auto rows = ReadTsv(Dir() / "T" / "la_lin_lm.tsv");
  ASSERT_GT(rows.size(), 1u);
  const int evals = static_cast<int>(rows[0].size()) - 1;
  ASSERT_EQ(rows[0][evals], "evals");
  for (std::size_t f = 1; f < rows.size(); ++f) {
    EXPECT_GE(std::stoi(rows[f][evals]), 15) << "frame " << f;
    EXPECT_LE(std::stoi(rows[f][evals]), 1000) << "frame " << f;
  }
}

/// The evals column of a trajectory, per frame.
std::vector<int> EvalsPerFrame(const fs::path& trajectory) {
  const auto rows = ReadTsv(trajectory);
  std::vector<int> evals;
  if (rows.empty()) return evals;
  const std::size_t column = rows[0].size() - 1;
  EXPECT_EQ(rows[0][column], "evals");
  for (std::size_t f = 1; f < rows.size(); ++f) evals.push_back(std::stoi(rows[f][column]));
  return evals;
}

void LaLinTracksWithTheSearchStages() {
  // The thesis's single search on every frame against the rigid pre-fit, the coarse-to-fine
  // simplex, two restarts of the first frame and the checked velocity prediction.
  const auto plain = Track("la_lin", " --coarse-scales none --first-frame-restarts 0");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(json::parse(plain.out)["predictions_kept"], 0);
  const std::vector<int> plain_evals = EvalsPerFrame(Dir() / "T" / "la_lin.tsv");
  const std::string d = Dir().string();
  const auto r = testing::RunPlavis(
      "track '" + d + "/T/natural.mp4' --model '" + d + "/M' --appearance la_lin --calibration '" +
      d + "/T/calibration' --start-time -0.25 --rigid-prefit true --coarse-scales 4,2 " +
      "--first-frame-restarts 2 " + "--prediction velocity-checked --quiet --json --out '" + d +
      "/T/la_lin_stages.tsv'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const auto rms =
      RmsPerFrame(Dir() / "M", Dir() / "T" / "ground_truth.tsv", Dir() / "T" / "la_lin_stages.tsv");
  EXPECT_LT(Median(rms), 3.0) << "la_lin median 3D RMS with the search stages";
  const std::vector<int> evals = EvalsPerFrame(Dir() / "T" / "la_lin_stages.tsv");
  ASSERT_EQ(evals.size(), plain_evals.size());
  // The first frame: the pre-fit (7 vertices at least), the searches at the scales 4 and 2 and
  // at 1 (14 at least each), then up to two restarts, each with its own budget N = 1000. The
  // thesis's single search spends one budget at most.
  EXPECT_GE(evals[0], 7 + 3 * 14);
  EXPECT_LE(evals[0], 6 * 1000);
  EXPECT_LE(plain_evals[0], 1000);
  // Frames 2 on evaluate both candidate starts first (2 evaluations), the search after.
  for (std::size_t f = 2; f < evals.size(); ++f) {
    EXPECT_GE(evals[f], 2 + 14) << "frame " << f;
    EXPECT_LE(evals[f], 2 + 1000) << "frame " << f;
  }
  const int kept = j["predictions_kept"].get<int>();
  EXPECT_GE(kept, 0);
  EXPECT_LE(kept, static_cast<int>(evals.size()) - 2);
}

void BadInputIsAClearErrorAndWritesNothing() {
  const std::string d = Dir().string();
  const auto missing_kind = testing::RunPlavis("track '" + d + "/T/natural.mp4' --model '" + d +
                                               "/M' --look teleconference "
                                               "--calibration '" +
                                               d + "/T/calibration' --out '" + d + "/x.tsv'");
  EXPECT_EQ(missing_kind.exit_code, 2);
  EXPECT_NE(missing_kind.err.find("teleconference"), std::string::npos) << missing_kind.err;
  EXPECT_NE(missing_kind.err.find("plavis appearance build"), std::string::npos)
      << missing_kind.err;
  const auto no_video =
      testing::RunPlavis("track '" + d + "/nothing.mp4' --model '" + d + "/M' --calibration '" + d +
                         "/T/calibration' --out '" + d + "/x.tsv'");
  EXPECT_EQ(no_video.exit_code, 2);
  EXPECT_NE(no_video.err.find("nothing.mp4"), std::string::npos) << no_video.err;
  // A video from another camera than the calibration's: the session's teleconference
  // calibration image is 384 × 576 too, so use frames of another size.
  fs::create_directories(Dir() / "small");
  testing::WriteText(Dir() / "small" / "bad.txt", "not a frame");
  const auto bad_calibration =
      testing::RunPlavis("track '" + d + "/T/natural.mp4' --model '" + d + "/M' --calibration '" +
                         d + "/small' --out '" + d + "/x.tsv'");
  EXPECT_EQ(bad_calibration.exit_code, 2);
  EXPECT_NE(bad_calibration.err.find("object.tsv"), std::string::npos) << bad_calibration.err;
  // The calibration of another camera (its image of another size than the video's frames).
  fs::create_directories(Dir() / "othercam");
  for (const char* f : {"object.tsv", "labels.tsv"})
    fs::copy_file(Dir() / "T" / "calibration" / f, Dir() / "othercam" / f,
                  fs::copy_options::overwrite_existing);
  core::WritePng(Dir() / "othercam" / "image.png", core::Image(720, 576));
  const auto other_camera =
      testing::RunPlavis("track '" + d + "/T/natural.mp4' --model '" + d + "/M' --calibration '" +
                         d + "/othercam' --out '" + d + "/x.tsv'");
  EXPECT_EQ(other_camera.exit_code, 2);
  EXPECT_NE(other_camera.err.find("384 × 576"), std::string::npos) << other_camera.err;
  EXPECT_NE(other_camera.err.find("720 × 576"), std::string::npos) << other_camera.err;
  const auto bad_option = Track("la_lin", " --pose loose");
  EXPECT_EQ(bad_option.exit_code, 2);
  EXPECT_NE(bad_option.err.find("--pose"), std::string::npos) << bad_option.err;
  const struct {
    std::string kind, extra, message;
  } optimiser_cases[] = {
      {"la_lin", " --optimiser simplex", "--optimiser: 'simplex'"},
      {"tex_lin", " --optimiser levenberg-marquardt", "only for la_lin and la_cst"},
      {"la_lin", " --optimiser levenberg-marquardt --lm-ftol -1", "--lm-ftol"},
      {"la_lin", " --optimiser levenberg-marquardt --lm-step-mm 0", "--lm-step-mm"},
      {"la_lin", " --prediction kalman", "--prediction: 'kalman'"},
      {"la_lin", " --coarse-scales 4,1", "--coarse-scales"},
      {"la_lin", " --coarse-scales 4,x", "--coarse-scales: 'x'"},
      {"la_lin", " --first-frame-restarts 50", "--first-frame-restarts"},
      {"la_lin", " --restarts -1", "--restarts"},
      {"la_lin", " --rigid-prefit true --rigid-step-mm 0", "--rigid-step-mm"},
      {"tex_lin", " --texture-normalisation global",
       "--texture-normalisation: 'global', expected texel or face"},
  };
  for (const auto& c : optimiser_cases) {
    const auto bad = testing::RunPlavis("track '" + d + "/T/natural.mp4' --model '" + d +
                                        "/M' --appearance " + c.kind + " --calibration '" + d +
                                        "/T/calibration' --out '" + d + "/x.tsv'" + c.extra);
    EXPECT_EQ(bad.exit_code, 2) << c.extra;
    EXPECT_NE(bad.err.find(c.message), std::string::npos) << c.extra << ": " << bad.err;
  }
  EXPECT_FALSE(fs::exists(Dir() / "x.tsv"));
}

TEST_F(TrackedTake, TracksATakeWithTexLinAndLaLinAndRefusesBadInput) {
  {
    SCOPED_TRACE("tex_lin");
    TexLinTracksTheTakeWithinAMillimetre();
  }
  {
    SCOPED_TRACE("la_lin, fixed pose");
    LaLinTracksWithTheFixedPoseToo();
  }
  {
    SCOPED_TRACE("la_lin, Levenberg-Marquardt");
    LaLinTracksWithLevenbergMarquardt();
  }
  {
    SCOPED_TRACE("la_lin, the search stages");
    LaLinTracksWithTheSearchStages();
  }
  {
    SCOPED_TRACE("bad input");
    BadInputIsAClearErrorAndWritesNothing();
  }
}

}  // namespace
}  // namespace plavis
