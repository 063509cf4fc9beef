// End-to-end tests of `plavis speaker record` (corpora/speaker/speaker_take.h): the take's
// folder (docs/FORMATS.md, "An utterance"), its video at the take's rate and length checked by
// ffprobe (an independent decoder), its calibration folder against the true camera, and bad
// options refused before anything is written.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/text.h"
#include "corpora/speaker/recording_session.h"
#include "corpora/speaker/tracking_camera.h"
#include "tests/test_util.h"

namespace plavis::speaker {
namespace {

// Times are k / fps in double, written in shortest round-trip form: two of them differ by
// 1 / fps up to double rounding (about 1e-17 s), far inside this bound.
constexpr double kDoubleRounding_s = 1e-9;

namespace fs = std::filesystem;
using nlohmann::json;

std::string Shell(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  pclose(pipe);
  return out;
}

std::vector<std::vector<std::string>> ReadTsv(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    std::vector<std::string> row;
    for (auto f : core::Split(line, '\t')) row.emplace_back(f);
    rows.push_back(row);
  }
  return rows;
}

double Number(const std::string& field) { return core::ParseDouble(field).value(); }

TEST(SpeakerRecord, TheTakeIsFilmedByTheLooksTrackingCameraAtTheTakesRate) {
  testing::TempDir dir;
  const fs::path take = dir / "take";
  const auto r = testing::RunPlavis(
      "speaker record aba --quiet --look teleconference --fps 25 "
      "--out '" +
      take.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"speech.wav", "speech.TextGrid", "ground_truth.tsv", "natural.mp4",
                        "calibration/object.tsv", "calibration/labels.tsv", "calibration/image.png",
                        "truth/camera.tsv", "take.json"})
    EXPECT_TRUE(fs::exists(take / f)) << f;

  // ground_truth.tsv: one row per frame at 25 Hz from −lead = −0.25 s.
  const auto gt = ReadTsv(take / "ground_truth.tsv");
  ASSERT_GT(gt.size(), 10u);
  const int rows = static_cast<int>(gt.size()) - 1;
  EXPECT_DOUBLE_EQ(Number(gt[1][0]), -0.25);
  EXPECT_NEAR(Number(gt[2][0]) - Number(gt[1][0]), 1.0 / 25, kDoubleRounding_s);

  // take.json agrees.
  std::ifstream j(take / "take.json");
  const json meta = json::parse(j);
  EXPECT_EQ(meta["format"], "plavis-take-1");
  EXPECT_EQ(meta["look"], "teleconference");
  EXPECT_EQ(meta["fps"], 25.0);
  EXPECT_EQ(meta["frames"], rows);
  EXPECT_EQ(meta["camera"]["name"], "tracking_teleconference");

  // natural.mp4, decoded by ffprobe: 25 frames/s and exactly one frame per trajectory row.
  const json probe = json::parse(Shell("ffprobe -v error -count_frames -show_streams -of json '" +
                                       (take / "natural.mp4").string() + "'"));
  bool video = false;
  for (const auto& s : probe["streams"]) {
    if (s["codec_type"] != "video") continue;
    video = true;
    EXPECT_EQ(s["r_frame_rate"], "25/1");
    EXPECT_EQ(std::stoi(s["nb_read_frames"].get<std::string>()), rows);
    EXPECT_EQ(s["width"], 384);
    EXPECT_EQ(s["height"], 576);
  }
  EXPECT_TRUE(video);

  // The true camera is the teleconference tracking camera, exactly.
  const auto cam = ReadTsv(take / "truth" / "camera.tsv");
  ASSERT_EQ(cam.size(), 2u);
  ASSERT_EQ(cam[1].size(), 15u);
  EXPECT_EQ(cam[1][0], "tracking_teleconference");
  const tracker::Camera truth = TrackingCamera(NaturalOptions::Look::kTeleconference);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(Number(cam[1][3 + k]), truth.P(k / 4, k % 4)) << k;

  // The calibration: the session's object, its beads labelled where the true camera projects
  // them, within 5σ of the labelling noise (σ = 0.25 px per coordinate: 5 · 0.25 · √2 px).
  const auto object = ReadTsv(take / "calibration" / "object.tsv");
  const CalibrationObject lazlo = MakeCalibrationObject(40, 20050704);
  ASSERT_EQ(object.size(), 41u);
  EXPECT_EQ(object[0], (std::vector<std::string>{"bead", "x", "y", "z"}));
  const auto labels = ReadTsv(take / "calibration" / "labels.tsv");
  EXPECT_EQ(labels[0], (std::vector<std::string>{"bead", "u", "v"}));
  EXPECT_GE(labels.size(), 13u);
  for (std::size_t i = 1; i < labels.size(); ++i) {
    int b = -1;
    for (std::size_t k = 1; k < object.size(); ++k)
      if (object[k][0] == labels[i][0]) b = static_cast<int>(k);
    ASSERT_GE(b, 1) << labels[i][0];
    const Eigen::Vector3d x(Number(object[b][1]), Number(object[b][2]), Number(object[b][3]));
    EXPECT_LT((x - lazlo.beads.col(b - 1)).norm(), 1e-4);  // 4 decimals in the file
    const Eigen::Vector2d uv(Number(labels[i][1]), Number(labels[i][2]));
    EXPECT_LT((tracker::Project(truth.P, x).value() - uv).norm(), 5 * 0.25 * std::sqrt(2.0))
        << labels[i][0];
  }
  const core::Image image = core::ReadPng(take / "calibration" / "image.png");
  EXPECT_EQ(image.width, 384);
  EXPECT_EQ(image.height, 576);
}

TEST(SpeakerRecord, HeadMotionOptionsReachTheGroundTruthAndTakeJson) {
  // σ = 2 mm per axis over the 1.3 s take: the ground truth's tx moves by more than 0.5 mm
  // (with the head rest it stays within 0.25 mm, head_motion_test.cc); without video.
  testing::TempDir dir;
  const fs::path take = dir / "take";
  const auto r = testing::RunPlavis(
      "speaker record aba --quiet --no-video --head-motion-mm 2 --head-motion-deg 1 --out '" +
      take.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(take / "natural.mp4"));
  std::ifstream j(take / "take.json");
  const json meta = json::parse(j);
  EXPECT_EQ(meta["head_motion"]["translation_sd_mm"], 2.0);
  EXPECT_EQ(meta["head_motion"]["rotation_sd_deg"], 1.0);
  EXPECT_EQ(meta["video"], false);
  const auto gt = ReadTsv(take / "ground_truth.tsv");
  ASSERT_EQ(gt[0][9], "tx");
  double lo = 1e9, hi = -1e9;
  for (std::size_t i = 1; i < gt.size(); ++i) {
    lo = std::min(lo, Number(gt[i][9]));
    hi = std::max(hi, Number(gt[i][9]));
  }
  EXPECT_GT(hi - lo, 0.5);
  const auto bad = testing::RunPlavis("speaker record aba --quiet --head-motion-deg 30 --out '" +
                                      (dir / "bad").string() + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--head-motion-deg"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

TEST(SpeakerRecord, SentenceNumbersSelectTheThesisSentences) {
  // Sentence 72 of the appendix, which stopped on the schwa before the phonemes were added.
  testing::TempDir dir;
  const auto r = testing::RunPlavis("speaker record --sentence 72 --no-video --quiet --out '" +
                                    (dir / "take").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream j(dir / "take" / "take.json");
  const json meta = json::parse(j);
  EXPECT_EQ(meta["sentence"], 72);
  EXPECT_EQ(meta["kind"], "sentence");
  EXPECT_EQ(meta["token"], "Annie s'ennuie loin de mes parents.");
  std::ifstream tg(dir / "take" / "speech.TextGrid");
  const std::string text((std::istreambuf_iterator<char>(tg)), {});
  for (const char* word : {"\"Annie\"", "\"s'ennuie\"", "\"parents\""})
    EXPECT_NE(text.find(word), std::string::npos) << word;
  EXPECT_NE(text.find("text = \"@\""), std::string::npos);  // a schwa, articulated
}

TEST(SpeakerRecord, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  testing::TempDir dir;
  const std::string out = " --quiet --out '" + (dir / "take").string() + "'";
  auto r = testing::RunPlavis("speaker record aba --look studio" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--look"), std::string::npos) << r.err;
  r = testing::RunPlavis("speaker record aba --fps 0" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--fps"), std::string::npos) << r.err;
  r = testing::RunPlavis("speaker record aba --fps 12.5" + out);
  EXPECT_EQ(r.exit_code, 2);
  r = testing::RunPlavis("speaker record --sentence 78" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--sentence: expected a sentence number from 1 to 77"), std::string::npos)
      << r.err;
  r = testing::RunPlavis("speaker record aba --sentence 3" + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "take"));
}

}  // namespace
}  // namespace plavis::speaker
