// Tests of the tracking camera (corpora/speaker/tracking_camera.h) and of the session's
// tracking folders: the camera is fixed in the WORLD frame, so a bead of a posture moved by a
// head pose must be DRAWN where tracker::Project(P_world, X_world) says. The checks find the
// beads' blue discs in the rendered pixels (their centroid) and compare with projections
// computed here from the true 3D points, never with anything the renderer reports.

#include "corpora/speaker/tracking_camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "core/text.h"
#include "tests/test_util.h"
#include "tracker/build/calibration.h"
#include "tracker/model/point_groups.h"

namespace plavis::speaker {
namespace {

namespace fs = std::filesystem;
constexpr double kDegree = M_PI / 180;
// Exact in real numbers: the frame's centre projected through the true P (values of a few
// hundred px), and a rotation by 90° (cos 90° is 6e-17 in double): double rounding only.
constexpr double kProjectionRounding_px = 1e-9;
constexpr double kRotationRounding_mm = 1e-12;

const VirtualSpeaker& Speaker() {
  static const VirtualSpeaker speaker;
  return speaker;
}

// A bead pixel: the bead colour (28, 52, 150), however shaded (down to about (8, 15, 50) in the
// calibration object's shadow), is the only thing with twice as much blue as red (skin is
// about (220, 168, 140), the backdrop (74, 82, 92), the calibration object grey).
bool Blue(const core::Rgb& p) { return p.b >= 2 * p.r + 10; }

// The centroid of the blue pixels within `radius` px of `guess` (pixel (i, j) has its centre at
// (i, j)); nullopt with fewer than 5 such pixels.
std::optional<Eigen::Vector2d> BlueCentroid(const core::Image& image, const Eigen::Vector2d& guess,
                                            int radius) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  const int cx = static_cast<int>(std::lround(guess.x()));
  const int cy = static_cast<int>(std::lround(guess.y()));
  for (int y = std::max(0, cy - radius); y <= std::min(image.height - 1, cy + radius); ++y) {
    for (int x = std::max(0, cx - radius); x <= std::min(image.width - 1, cx + radius); ++x) {
      if ((Eigen::Vector2d(x, y) - guess).norm() > radius || !Blue(image.at(x, y))) continue;
      sum += Eigen::Vector2d(x, y);
      ++n;
    }
  }
  if (n < 5) return std::nullopt;
  return sum / n;
}

// Beads of a world posture that face the camera squarely (cosine > 0.8, so the disc is whole)
// and are isolated (no other facing bead projected within 10 px): their world positions.
std::vector<Eigen::Vector3d> ClearBeads(const Posture& world, const stimuli::View& view,
                                        const tracker::Camera& camera) {
  const Eigen::Vector3d centre = stimuli::ViewCameraPosition(view);
  std::vector<Eigen::Vector3d> facing, squarely;
  for (std::size_t i = 0; i < Speaker().points().size(); ++i) {
    if (!Speaker().points()[i].InGroup(tracker::groups::kBead)) continue;
    const Eigen::Vector3d x = world.points.col(i);
    const double cosine = world.normals.col(i).dot((centre - x).normalized());
    if (cosine > 0) facing.push_back(x);
    if (cosine > 0.8) squarely.push_back(x);
  }
  std::vector<Eigen::Vector3d> out;
  for (const auto& x : squarely) {
    const Eigen::Vector2d uv = tracker::Project(camera.P, x).value();
    int near = 0;
    for (const auto& y : facing) near += (tracker::Project(camera.P, y).value() - uv).norm() < 10;
    if (near == 1) out.push_back(x);  // itself only
  }
  return out;
}

NaturalOptions Clean(NaturalOptions::Look look) {
  NaturalOptions o;
  o.look = look;
  o.camera_noise = 0;
  return o;
}

TEST(TrackingCamera, TheViewCentreProjectsOnTheImageCentre) {
  // The View's pinhole has its principal point at the image's centre, ((W−1)/2, (H−1)/2) =
  // (191.5, 287.5) for 384 × 576, and looks at View::centre: (0, 20, 10) for the beads look,
  // (0, 22, 10) for teleconference (speaker_video.cc). P is scaled to P34 = 1.
  for (const auto look : TrackingLooks()) {
    const tracker::Camera camera = TrackingCamera(look);
    EXPECT_EQ(camera.name, "tracking_" + LookName(look));
    EXPECT_EQ(camera.width, 384);
    EXPECT_EQ(camera.height, 576);
    EXPECT_DOUBLE_EQ(camera.P(2, 3), 1.0);
    const Eigen::Vector3d centre = look == NaturalOptions::Look::kBeads
                                       ? Eigen::Vector3d(0, 20, 10)
                                       : Eigen::Vector3d(0, 22, 10);
    const Eigen::Vector2d uv = tracker::Project(camera.P, centre).value();
    EXPECT_NEAR(uv.x(), 191.5, kProjectionRounding_px);
    EXPECT_NEAR(uv.y(), 287.5, kProjectionRounding_px);
  }
  EXPECT_EQ(ParseLook("teleconference", "--look"), NaturalOptions::Look::kTeleconference);
  EXPECT_THROW(ParseLook("studio", "--look"), core::InputError);
}

TEST(TrackingCamera, InWorldAppliesTheHeadPose) {
  // By hand: R = Rz(90°) maps x to y; (1, 0, 0) → (0, 1, 0), plus t = (1, 2, 3) → (1, 3, 3);
  // the normal (1, 0, 0) → (0, 1, 0), unmoved by t.
  Posture p;
  p.points = Eigen::Matrix3Xd(3, 1);
  p.points << 1, 0, 0;
  p.normals = p.points;
  p.mesh.vertices = p.points;
  tracker::RigidMotion pose;
  pose.t = Eigen::Vector3d(1, 2, 3);
  pose.r = Eigen::Vector3d(0, 0, 90 * kDegree);
  const Posture w = InWorld(p, pose);
  EXPECT_NEAR((w.points.col(0) - Eigen::Vector3d(1, 3, 3)).norm(), 0, kRotationRounding_mm);
  EXPECT_NEAR((w.mesh.vertices.col(0) - Eigen::Vector3d(1, 3, 3)).norm(), 0, kRotationRounding_mm);
  EXPECT_NEAR((w.normals.col(0) - Eigen::Vector3d(0, 1, 0)).norm(), 0, kRotationRounding_mm);
}

TEST(TrackingCamera, BeadsAreDrawnWhereTheirWorldPositionsProject) {
  // A head pose far larger than the studio's (12 mm, 7°): drawing the posture in the skull
  // frame instead of the world frame would put every bead 5 px or more away.
  tracker::RigidMotion pose;
  pose.t = Eigen::Vector3d(12, -8, 6);
  pose.r = Eigen::Vector3d(4, -7, 5) * kDegree;
  const Posture skull = Speaker().Articulate(TargetOf("a"));
  const Posture world = InWorld(skull, pose);
  NaturalFilm film(Speaker(), Clean(NaturalOptions::Look::kBeads));
  const tracker::Camera camera = TrackingCamera(NaturalOptions::Look::kBeads);
  const core::Image image = film.Frame(world, 0);
  const std::vector<Eigen::Vector3d> beads = ClearBeads(world, film.view(), camera);
  ASSERT_GE(beads.size(), 20u);
  double worst = 0;
  for (const auto& x : beads) {
    const Eigen::Vector2d uv = tracker::Project(camera.P, x).value();
    const auto found = BlueCentroid(image, uv, 5);
    ASSERT_TRUE(found) << "no bead drawn near " << uv.transpose();
    worst = std::max(worst, (*found - uv).norm());
    // Where the skull-frame position would have projected: far away.
    const Eigen::Vector3d in_skull = pose.ApplyInverse(x);
    EXPECT_GT((tracker::Project(camera.P, in_skull).value() - uv).norm(), 5);
  }
  // A disc of radius 1.5 mm at 2 px/mm is about 3 px in radius; its centroid is its centre
  // up to the pixel quantisation of its border (a few tenths of a pixel).
  EXPECT_LT(worst, 1.0) << beads.size() << " beads";
}

TEST(TrackingCamera, CalibrationLabelsAgreeWithTheImageAndCalibrateTheCamera) {
  const CalibrationObject object = MakeCalibrationObject(40, 20050704);
  for (const auto look : TrackingLooks()) {
    SCOPED_TRACE(LookName(look));
    NaturalFilm film(Speaker(), NaturalOptions{.look = look});  // with camera noise (σ 2)
    const tracker::Camera camera = TrackingCamera(look);
    core::Rng rng(7);
    const CalibrationShot shot = FilmCalibration(film, camera, object, 0.25, rng);
    std::fprintf(stderr, "%s: %zu calibration beads labelled\n", LookName(look).c_str(),
                 shot.labels.size());
    ASSERT_GE(shot.labels.size(), 12u);
    EXPECT_EQ(shot.image.width, 384);
    EXPECT_EQ(shot.image.height, 576);
    // Each label is on its drawn bead: the disc's centroid within 1 px (the labelling noise is
    // 0.25 px per coordinate, the disc 2 mm, 4-6 px in radius).
    std::vector<tracker::Correspondence> correspondences;
    for (const auto& [name, uv] : shot.labels) {
      const auto found = BlueCentroid(shot.image, uv, 8);
      ASSERT_TRUE(found) << name;
      const auto it = std::find(object.names.begin(), object.names.end(), name);
      const int b = static_cast<int>(it - object.names.begin());
      const double cosine = object.normals.col(b).dot(
          (stimuli::ViewCameraPosition(film.view()) - object.beads.col(b)).normalized());
      EXPECT_GT(cosine, 0.35) << name;  // labelled only when seen squarely enough
      EXPECT_LT((*found - uv).norm(), 1.0) << name;
      correspondences.push_back({name, object.beads.col(it - object.names.begin()), uv});
    }
    // DLT on the labels: the true camera's projections again, within 0.5 px over the labelled
    // beads (the calibrated camera's error is about σ √(11 / 2N) ≈ 0.15 px for N = 20).
    const tracker::CalibrationResult result = tracker::Calibrate(camera.name, correspondences);
    for (const auto& c : correspondences) {
      const Eigen::Vector2d truth = tracker::Project(camera.P, c.world).value();
      EXPECT_LT((tracker::Project(result.P, c.world).value() - truth).norm(), 0.5) << c.point;
    }
  }
}

// A TSV file as rows of fields (header first).
std::vector<std::vector<std::string>> ReadTsv(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    for (auto f : core::Split(line, '\t')) row.emplace_back(f);
    rows.push_back(row);
  }
  return rows;
}

double Number(const std::string& field) { return core::ParseDouble(field).value(); }

TEST(RecordSession, TheTrackingCameraFilmsEveryVisemeAtItsTruePose) {
  // A short session (4 visemes) with the studio's head motion (σ 2 mm, 1°). From the files
  // only: the true 3D points (skull frame) moved by the true head poses, projected by the true
  // tracking camera, fall on the beads drawn in the training images.
  testing::TempDir dir;
  StudioOptions options;
  options.visemes = {"rest", "a", "ibi", "uvu"};
  options.tracking_supersample = 1;
  RecordSession(Speaker(), options, dir / "s", true);
  const fs::path s = dir / "s";
  for (const auto look : TrackingLooks()) {
    const fs::path t = s / "tracking" / LookName(look);
    for (const char* f : {"calibration/object.tsv", "calibration/labels.tsv",
                          "calibration/image.png", "visemes.tsv"})
      EXPECT_TRUE(fs::exists(t / f)) << t / f;
    const auto rows = ReadTsv(t / "visemes.tsv");
    ASSERT_EQ(rows.size(), 5u);
    EXPECT_EQ(rows[0], (std::vector<std::string>{"viseme", "image"}));
    EXPECT_EQ(rows[3], (std::vector<std::string>{"ibi", "images/003-ibi.png"}));
    const auto labels = ReadTsv(t / "calibration" / "labels.tsv");
    EXPECT_EQ(labels[0], (std::vector<std::string>{"bead", "u", "v"}));
    EXPECT_GE(labels.size(), 13u);
    // The true camera, exactly (numbers written in their shortest exact form).
    const auto cam = ReadTsv(s / "truth" / "tracking" / LookName(look) / "camera.tsv");
    ASSERT_EQ(cam.size(), 2u);
    ASSERT_EQ(cam[1].size(), 15u);
    const tracker::Camera truth = TrackingCamera(look);
    for (int k = 0; k < 12; ++k) EXPECT_EQ(Number(cam[1][3 + k]), truth.P(k / 4, k % 4)) << k;
  }
  // Beads look: the bead of every viseme where the files say.
  std::map<std::string, tracker::RigidMotion> poses;
  for (const auto& row : ReadTsv(s / "truth" / "head_poses.tsv")) {
    if (row[0] == "viseme") continue;
    poses[row[0]].t = Eigen::Vector3d(Number(row[1]), Number(row[2]), Number(row[3]));
    poses[row[0]].r = Eigen::Vector3d(Number(row[4]), Number(row[5]), Number(row[6]));
  }
  std::map<std::string, std::map<std::string, Eigen::Vector3d>> points;
  for (const auto& row : ReadTsv(s / "truth" / "points3d.tsv")) {
    if (row[0] == "viseme") continue;
    points[row[0]][row[1]] = Eigen::Vector3d(Number(row[2]), Number(row[3]), Number(row[4]));
  }
  const tracker::Camera camera = TrackingCamera(NaturalOptions::Look::kBeads);
  for (std::size_t v = 0; v < options.visemes.size(); ++v) {
    const std::string& name = options.visemes[v];
    SCOPED_TRACE(name);
    const core::Image image = core::ReadPng(
        s / "tracking" / "beads" / core::Format("images/%03zu-%s.png", v + 1, name.c_str()));
    ASSERT_EQ(image.width, 384);
    ASSERT_EQ(image.height, 576);
    const Posture posture = Speaker().Articulate(TargetOf(name));  // for the normals only
    const Posture world = InWorld(posture, poses[name]);
    int checked = 0;
    for (const auto& x : ClearBeads(world, PresentationView(), camera)) {
      // The same bead's true position from the files (the posture above is the canonical one,
      // the session's has the token's variability: look the point up by position).
      std::string bead;
      for (std::size_t i = 0; i < Speaker().points().size(); ++i)
        if ((world.points.col(i) - x).norm() < 1e-9) bead = Speaker().points()[i].name;
      const Eigen::Vector3d truth = poses[name].Apply(points[name].at(bead));
      const Eigen::Vector2d uv = tracker::Project(camera.P, truth).value();
      const auto found = BlueCentroid(image, uv, 5);
      if (!found) continue;  // the token's variability may have turned it away a little
      EXPECT_LT((*found - uv).norm(), 1.0) << bead;
      ++checked;
    }
    EXPECT_GE(checked, 15);
  }
}

}  // namespace
}  // namespace plavis::speaker
