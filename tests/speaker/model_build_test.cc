// End to end: the virtual studio films the virtual speaker, and the shape model is built from
// the labels alone, as the thesis does (chapter 1). The thresholds are those of docs/SPEAKER.md
// ("The model": the thesis's table 1.1 and fig. 1.6, and the project's targets) — independent of
// the code under test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/error.h"
#include "corpora/speaker/recording_session.h"
#include "tests/test_util.h"
#include "tracker/build/model_builder.h"

namespace plavis {
namespace {

namespace fs = std::filesystem;

/// One filmed session shared by the tests of this file (filming takes a fraction of a second,
/// building the model too, but there is no need to do it ten times).
class ModelBuild : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    speaker::StudioOptions studio;
    studio.tracking = false;  // the four views only (the tracking camera: tracking_camera_test)
    speaker::RecordSession(speaker::VirtualSpeaker(), studio, dir_->path() / "session", true);
    session_ = new tracker::SessionData(tracker::ReadSession(dir_->path() / "session"));
    tracker::BuildOptions options;
    options.quiet = true;
    result_ = new tracker::BuildResult(tracker::BuildModel(*session_, options));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete session_;
    delete dir_;
  }
  static testing::TempDir* dir_;
  static tracker::SessionData* session_;
  static tracker::BuildResult* result_;
};
testing::TempDir* ModelBuild::dir_ = nullptr;
tracker::SessionData* ModelBuild::session_ = nullptr;
tracker::BuildResult* ModelBuild::result_ = nullptr;

TEST_F(ModelBuild, SessionHasTheThesisDesign) {
  EXPECT_EQ(session_->visemes.size(), 68u);
  EXPECT_EQ(session_->cameras.size(), 4u);
  EXPECT_GE(session_->object_beads.size(), 30u);
  int beads = 0, lips = 0;
  for (const auto& p : session_->points) {
    beads += p.InGroup("bead");
    lips += p.InGroup("lips");
  }
  EXPECT_GE(beads, 240);
  EXPECT_EQ(lips, 30);
  ASSERT_TRUE(session_->truth.has_value());
}

TEST_F(ModelBuild, CalibrationAndTriangulationReachTheirTargets) {
  const auto& r = result_->report;
  for (const auto& [camera, rms] : r["calibration_rms_px"].items()) {
    EXPECT_LT(rms.get<double>(), 0.5) << camera;  // issue: < 0.5 px
  }
  EXPECT_LT(r["triangulation_median_mm"].get<double>(), 0.2);  // issue: median < 0.2 mm
}

TEST_F(ModelBuild, SevenParametersModelTheSpeakerAsWellAsARealOne) {
  const auto& r = result_->report;
  // Table 1.1: 93-97 % for real speakers; fig. 1.6: median ≈ 0.5 mm, every viseme < 1 mm.
  EXPECT_GE(r["variance_explained"]["cumulative"].get<double>(), 93.0);
  EXPECT_LT(r["variance_explained"]["cumulative"].get<double>(), 99.9);  // not a perfect fit
  EXPECT_LE(r["modelling_error_median_mm"].get<double>(), 0.6);
  for (const auto& [viseme, rms] : r["viseme_rms_mm"].items())
    EXPECT_LT(rms.get<double>(), 1.0) << viseme;
}

TEST_F(ModelBuild, ParametersMeanWhatTheirNamesSay) {
  // The target of docs/SPEAKER.md ("The model"): |r| ≥ 0.9 with the world's control of the same
  // name, over the visemes of the default session (other studio seeds give 0.82-0.96 for lips1,
  // lips2 and lips4: see docs/SPEAKER.md).
  const auto& c = result_->report["parameter_control_correlation"];
  for (const char* p : {"jaw1", "lips1", "lips2", "lips3", "lips4", "jaw2", "lar1"}) {
    ASSERT_TRUE(c.contains(p)) << p;
    EXPECT_GE(std::abs(c[p]["r"].get<double>()), 0.9) << p << " vs " << c[p]["control"];
  }
}

// ---- Bad input: each case edits a copy of the session ----------------------------------

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

/// Keeps the lines of `file` for which keep(line) is true (the header always).
void Filter(const fs::path& file, const std::function<bool(const std::string&)>& keep) {
  std::istringstream in(Slurp(file));
  std::string line, out;
  bool header = true;
  while (std::getline(in, line)) {
    if (header || keep(line)) out += line + "\n";
    header = false;
  }
  testing::WriteText(file, out);
}

std::string BuildError(const fs::path& session) {
  try {
    tracker::BuildOptions options;
    options.quiet = true;
    tracker::BuildModel(tracker::ReadSession(session), options);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "no error";
}

fs::path CopySession(const testing::TempDir& tmp, const fs::path& from) {
  const fs::path to = tmp / "session";
  fs::copy(from, to, fs::copy_options::recursive);
  return to;
}

TEST_F(ModelBuild, TooFewCalibrationLabelsNameTheCamera) {
  testing::TempDir tmp;
  const fs::path s = CopySession(tmp, dir_->path() / "session");
  int kept = 0;
  Filter(s / "calibration" / "labels.tsv",
         [&](const std::string& l) { return l.rfind("front_left\t", 0) != 0 || kept++ < 5; });
  EXPECT_EQ(BuildError(s), "camera 'front_left': 5 correspondences, need at least 6");
}

TEST_F(ModelBuild, CoplanarCalibrationObjectIsRefused) {
  testing::TempDir tmp;
  const fs::path s = CopySession(tmp, dir_->path() / "session");
  std::istringstream in(Slurp(s / "calibration" / "object.tsv"));
  std::string line, out;
  std::getline(in, line);
  out = line + "\n";
  while (std::getline(in, line)) out += line.substr(0, line.rfind('\t')) + "\t0\n";  // z = 0
  testing::WriteText(s / "calibration" / "object.tsv", out);
  const std::string error = BuildError(s);
  EXPECT_NE(error.find("coplanar"), std::string::npos) << error;
  EXPECT_NE(error.find("camera '"), std::string::npos) << error;
}

TEST_F(ModelBuild, PointSeenInOneViewNamesVisemeAndPoint) {
  testing::TempDir tmp;
  const fs::path s = CopySession(tmp, dir_->path() / "session");
  int kept = 0;
  Filter(s / "labels.tsv", [&](const std::string& l) {
    return l.rfind("aba\t", 0) != 0 || l.find("\tlip_outer_00\t") == std::string::npos ||
           kept++ < 1;
  });
  EXPECT_EQ(BuildError(s), "viseme 'aba': point 'lip_outer_00': seen in 1 view, needs at least 2");
}

TEST_F(ModelBuild, VisemeMissingAGroupsPointsIsAnError) {
  testing::TempDir tmp;
  const fs::path s = CopySession(tmp, dir_->path() / "session");
  Filter(s / "labels.tsv", [&](const std::string& l) {
    return l.rfind("ibi\t", 0) != 0 || l.find("\tlip_") == std::string::npos;
  });
  const std::string error = BuildError(s);
  EXPECT_EQ(error.rfind("viseme 'ibi': point 'lip_", 0), 0u) << error;
  EXPECT_NE(error.find("seen in 0 views"), std::string::npos) << error;
}

TEST_F(ModelBuild, NanCoordinateNamesFileLineAndColumn) {
  testing::TempDir tmp;
  const fs::path s = CopySession(tmp, dir_->path() / "session");
  std::string text = Slurp(s / "labels.tsv");
  const auto second_line = text.find('\n') + 1;
  const auto u_start = text.find('\t', text.find('\t', text.find('\t', second_line) + 1) + 1) + 1;
  const auto u_end = text.find('\t', u_start);
  text.replace(u_start, u_end - u_start, "nan");
  testing::WriteText(s / "labels.tsv", text);
  EXPECT_EQ(BuildError(s),
            (s / "labels.tsv").string() + ":2: column 'u': expected a finite number, got 'nan'");
}

TEST_F(ModelBuild, FailedBuildLeavesNoModelFolder) {
  testing::TempDir tmp;
  const fs::path s = CopySession(tmp, dir_->path() / "session");
  Filter(s / "calibration" / "labels.tsv",
         [](const std::string& l) { return l.rfind("profile_right\t", 0) != 0; });
  const auto r = testing::RunPlavis("model build '" + s.string() + "' --out '" +
                                    (tmp / "model").string() + "' --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("camera 'profile_right': 0 correspondences"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "model"));
}

}  // namespace
}  // namespace plavis
