// End-to-end test of `plavis appearance build` on a small session filmed by the virtual
// studio (15 visemes, both looks), checked against what the studio knows (its truth: the
// tracking camera, the head poses) and against an independent reading of the images.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <Eigen/Geometry>

#include "core/image.h"
#include "core/json.h"
#include "corpora/speaker/recording_session.h"
#include "corpora/speaker/virtual_speaker.h"
#include "tests/test_util.h"
#include "tracker/appearance/appearance_model.h"
#include "tracker/build/model_builder.h"
#include "tracker/fit/inversion.h"
#include "tracker/model/face_mesh.h"

namespace plavis::tracker {
namespace {
namespace fs = std::filesystem;
// The same product computed twice in double: only rounding (about 1e-15 px) differs.
constexpr double kDoubleRounding_px = 1e-9;

/// A TSV file as rows of named fields.
std::vector<std::map<std::string, std::string>> ReadTsv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string f; std::getline(h, f, '\t');) header.push_back(f);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::map<std::string, std::string> row;
    std::size_t k = 0;
    for (std::string f; std::getline(s, f, '\t'); ++k) row[header.at(k)] = f;
    rows.push_back(row);
  }
  return rows;
}

Matrix34 CameraOf(const std::map<std::string, std::string>& row) {
  Matrix34 p;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j)
      p(i, j) = std::stod(row.at("P" + std::to_string(i + 1) + std::to_string(j + 1)));
  }
  return p;
}

/// The session (15 visemes, both looks, supersample 1) and its shape model, built once.
struct Studio {
  testing::TempDir dir;
  fs::path session = dir / "session", model = dir / "model";
  Studio() {
    const speaker::VirtualSpeaker person;
    speaker::StudioOptions options;
    options.visemes = {"i",   "e",   "a",   "o",   "u",   "y",   "2",  "ipi",
                       "aba", "ufu", "asa", "iSi", "ala", "uku", "ama"};
    options.tracking_supersample = 1;
    speaker::RecordSession(person, options, session, true);
    BuildOptions build;
    build.quiet = true;
    const SessionData data = ReadSession(session);
    WriteModelFolder(BuildModel(data, build), data, model);
  }
};
Studio& TheStudio() {
  static Studio studio;
  return studio;
}

TEST(AppearanceCli, BuildsTheFourKindsOfALook) {
  Studio& s = TheStudio();
  const auto run = testing::RunPlavis("appearance build '" + s.session.string() + "' --model '" +
                                      s.model.string() + "' --look teleconference --quiet --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const fs::path look = s.model / "appearance" / "teleconference";
  for (const char* f : {"training.tsv", "camera.tsv", "appearance-report.json",
                        "appearance-report.html", "tex_lin/appearance.json", "tex_lin/texels.tsv",
                        "tex_lin/texture.f32", "tex_cst/texture.f32", "la_lin/descriptors.tsv",
                        "la_cst/descriptors.tsv", "figures/fig2.11-selected-points.png",
                        "figures/fig2.3-eigenvisemes.png", "figures/fig2.6-texture-rms.svg"}) {
    EXPECT_TRUE(fs::is_regular_file(look / f)) << f;
  }
  const core::Json report = core::Json::parse(run.out);
  EXPECT_EQ(report["look"], "teleconference");

  // training.tsv: 15 visemes, round(0.2 × 15) = 3 held out at positions 2, 7, 12 of
  // visemes.tsv (the next one where the reference falls).
  const auto training = ReadTsv(look / "training.tsv");
  ASSERT_EQ(training.size(), 15u);
  const std::string reference = report["training"]["reference_viseme"];
  std::vector<int> expected_test;
  for (const int p : {2, 7, 12})
    expected_test.push_back(training[p].at("viseme") == reference ? p + 1 : p);
  for (int v = 0; v < 15; ++v) {
    const bool test =
        std::find(expected_test.begin(), expected_test.end(), v) != expected_test.end();
    EXPECT_EQ(training[v].at("split"), test ? "test" : "train") << v;
  }

  const Matrix34 calibrated = CameraOf(ReadTsv(look / "camera.tsv").at(0));
  const Matrix34 truth =
      CameraOf(ReadTsv(s.session / "truth" / "tracking" / "teleconference" / "camera.tsv").at(0));

  // Head poses: the model's skull frame is not the studio's, but it is the same rigid offset
  // for every viseme, so the pose of each viseme relative to the first is the true one's.
  const auto poses = ReadTsv(s.session / "truth" / "head_poses.tsv");
  const auto motion = [](const std::map<std::string, std::string>& row, double angle_unit) {
    RigidMotion m;
    m.t =
        Eigen::Vector3d(std::stod(row.at("tx")), std::stod(row.at("ty")), std::stod(row.at("tz")));
    m.r = angle_unit * Eigen::Vector3d(std::stod(row.at("rx")), std::stod(row.at("ry")),
                                       std::stod(row.at("rz")));
    return m;
  };
  constexpr double kDegree = std::numbers::pi / 180;
  const RigidMotion first = motion(training[0], kDegree), first_truth = motion(poses[0], 1.0);
  for (int v = 1; v < 15; ++v) {
    const RigidMotion m = motion(training[v], kDegree), t = motion(poses[v], 1.0);
    const Eigen::Matrix3d relative = m.Rotation() * first.Rotation().transpose();
    const Eigen::Matrix3d relative_truth = t.Rotation() * first_truth.Rotation().transpose();
    const double angle = Eigen::AngleAxis<double>(relative * relative_truth.transpose()).angle();
    EXPECT_LT(angle, 0.5 * kDegree) << training[v].at("viseme");
    const Eigen::Vector3d shift = m.t - relative * first.t,
                          shift_truth = t.t - relative_truth * first_truth.t;
    EXPECT_LT((shift - shift_truth).norm(), 1.0) << training[v].at("viseme");
  }

  // The calibrated camera projects the face like the studio's true camera: the DLT (11
  // unknowns) rests on the 18 beads this camera sees, labelled with 0.25 px of noise per
  // coordinate, so about 0.5 px of error is expected on the face (measured 0.54 px on average,
  // 1.7 px at worst, at the throat outside the beads' image span); a wrong camera is many px off.
  const ShapeModel face = LoadShapeModel(s.model);
  const Eigen::Matrix3Xd neutral = PosedPoints(face, Eigen::VectorXd::Zero(7), first);
  double sum = 0, worst = 0;
  for (Eigen::Index p = 0; p < neutral.cols(); ++p) {
    const double e =
        (*Project(calibrated, neutral.col(p)) - *Project(truth, neutral.col(p))).norm();
    sum += e, worst = std::max(worst, e);
  }
  EXPECT_LT(worst, 2.5);
  EXPECT_LT(sum / neutral.cols(), 0.8);

  // tex_cst is the reference image's texture: each texel is the reference image's pixel
  // nearest to where the texel's 3D point projects, read here with libpng (core::ReadPng) and
  // projected with tracker::Project.
  const ShapeModel shape = LoadShapeModel(s.model);
  const TextureModel cst = LoadTextureModel(look / "tex_cst", shape);
  const auto row = std::find_if(training.begin(), training.end(),
                                [&](const auto& r) { return r.at("viseme") == reference; });
  ASSERT_NE(row, training.end());
  Eigen::VectorXd alpha(7);
  for (int k = 0; k < 7; ++k) alpha(k) = std::stod(row->at(kParameterNames[k]));
  const Eigen::Matrix3Xd points = shape.SynthesizePoints(alpha);
  const RigidMotion pose = motion(*row, kDegree);
  const auto tracking = ReadTsv(s.session / "tracking" / "teleconference" / "visemes.tsv");
  const auto image_row = std::find_if(tracking.begin(), tracking.end(),
                                      [&](const auto& r) { return r.at("viseme") == reference; });
  const core::Image image =
      core::ReadPng(s.session / "tracking" / "teleconference" / image_row->at("image"));
  int checked = 0, equal = 0;
  for (int t = 0; t < cst.space.texel_count(); t += 7) {
    if (!cst.valid[t]) continue;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      x += cst.space.weights[3 * t + k] * points.col(cst.space.triangles[cst.space.triangle[t]][k]);
    const Eigen::Vector2d uv = *Project(calibrated, pose.Apply(x));
    const core::Rgb p =
        image.at(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
    ++checked;
    equal += cst.t0(3 * t) == p.r && cst.t0(3 * t + 1) == p.g && cst.t0(3 * t + 2) == p.b;
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(equal, 0.99 * checked);  // a texel within 1e-4 px of a pixel border may round apart

  // The local models hold the same selected points, 8 components each.
  const LocalAppearanceModel lin = LoadLocalAppearanceModel(look / "la_lin", shape);
  const LocalAppearanceModel la_cst = LoadLocalAppearanceModel(look / "la_cst", shape);
  EXPECT_EQ(lin.points, la_cst.points);
  EXPECT_EQ(lin.la0.size(), 8 * static_cast<Eigen::Index>(lin.points.size()));
  EXPECT_NEAR(lin.filter.sigma_px, 5.4174 * lin.px_per_mm / 3, kDoubleRounding_px);
}

TEST(AppearanceCli, RebuildingOneKindKeepsTheOthers) {
  Studio& s = TheStudio();
  const std::string args = "appearance build '" + s.session.string() + "' --model '" +
                           s.model.string() + "' --look beads --quiet";
  ASSERT_EQ(testing::RunPlavis(args + " --kinds la_cst").exit_code, 0);
  const fs::path look = s.model / "appearance" / "beads";
  EXPECT_TRUE(fs::is_directory(look / "la_cst"));
  EXPECT_FALSE(fs::exists(look / "tex_lin"));
  const auto run =
      testing::RunPlavis(args + " --kinds tex_lin --texture-sampling bilinear --texel-mm 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::is_regular_file(look / "la_cst" / "descriptors.tsv"));
  const TextureModel tex = LoadTextureModel(look / "tex_lin", LoadShapeModel(s.model));
  EXPECT_EQ(tex.sampling, TextureSampling::kBilinear);
  EXPECT_EQ(tex.space.texel_mm, 2);
}

/// 3 max_k ‖M_X[p, k]‖ of every point of MODEL/modes.tsv, read here: how far (mm) one
/// parameter moves the point at ±3σ.
std::map<std::string, double> ArticulatoryReach(const fs::path& model) {
  std::map<std::string, std::vector<double>> squared;  // point → per parameter Σ_xyz m²
  for (const auto& row : ReadTsv(model / "modes.tsv")) {
    const std::string coordinate = row.at("coordinate");
    auto& s = squared[coordinate.substr(0, coordinate.rfind('.'))];
    s.resize(row.size() - 1, 0);
    std::size_t k = 0;
    for (const auto& [column, value] : row) {
      if (column == "coordinate") continue;
      s[k++] += std::pow(std::stod(value), 2);
    }
  }
  std::map<std::string, double> reach;
  for (const auto& [point, s] : squared)
    reach[point] = 3 * std::sqrt(*std::max_element(s.begin(), s.end()));
  return reach;
}

// The rigid points added to the thesis's selection (not in the thesis): points that no
// parameter moves by more than 0.5 mm at ±3σ, by the model's own modes read here, none of the
// thesis's per-parameter points, and the model's points exactly the union of both; with
// --rigid-points 0 the thesis's selection alone.
TEST(AppearanceCli, RigidPointsAreThoseTheArticulationDoesNotMove) {
  Studio& s = TheStudio();
  testing::TempDir dir;
  const fs::path model = dir / "model";
  fs::copy(s.model, model, fs::copy_options::recursive);
  const std::map<std::string, double> reach = ArticulatoryReach(model);
  const auto build = [&](int rigid) {
    const auto run = testing::RunPlavis("appearance build '" + s.session.string() + "' --model '" +
                                        model.string() + "' --look beads --kinds la_lin " +
                                        "--quiet --json --rigid-points " + std::to_string(rigid));
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return core::Json::parse(run.out)["local"];
  };
  const auto names_of = [](const core::Json& list) {
    std::set<std::string> names;
    for (const auto& n : list) names.insert(n.get<std::string>());
    return names;
  };
  const auto model_points = [&] {
    const LocalAppearanceModel lin =
        LoadLocalAppearanceModel(model / "appearance" / "beads" / "la_lin", LoadShapeModel(model));
    return std::set<std::string>(lin.point_names.begin(), lin.point_names.end());
  };

  const core::Json with = build(20);
  const std::set<std::string> rigid = names_of(with["rigid_points"]);
  std::set<std::string> thesis;
  for (const auto& [parameter, list] : with["selected_per_parameter"].items())
    for (const auto& n : list) thesis.insert(n.get<std::string>());
  ASSERT_GE(rigid.size(), 6u);  // forehead, brows, eye corners, nose: about 20 on this face
  EXPECT_LE(rigid.size(), 20u);
  for (const std::string& p : rigid) {
    EXPECT_LE(reach.at(p), 0.5) << p;
    EXPECT_EQ(thesis.count(p), 0u) << p;
  }
  std::set<std::string> both = thesis;
  both.insert(rigid.begin(), rigid.end());
  EXPECT_EQ(model_points(), both);
  EXPECT_EQ(with["selected_count"].get<std::size_t>(), both.size());

  // Fewer asked: a subset of the same points.
  const std::set<std::string> three = names_of(build(3)["rigid_points"]);
  EXPECT_EQ(three.size(), 3u);
  for (const std::string& p : three) EXPECT_EQ(rigid.count(p), 1u) << p;

  const core::Json without = build(0);
  EXPECT_TRUE(without["rigid_points"].empty());
  EXPECT_EQ(model_points(), thesis);
}

TEST(AppearanceCli, BadInputFailsCleanly) {
  Studio& s = TheStudio();
  const std::string base =
      "appearance build '" + s.session.string() + "' --model '" + s.model.string() + "'";
  auto run = testing::RunPlavis(base + " --look profile --quiet");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--look: 'profile', expected beads or teleconference"), std::string::npos)
      << run.err;
  run = testing::RunPlavis(base + " --kinds tex_lin,la --quiet");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--kinds: 'la'"), std::string::npos) << run.err;
  run = testing::RunPlavis("appearance build '" + s.session.string() + "' --model '" +
                           (s.dir / "nowhere").string() + "' --quiet");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("not a model folder"), std::string::npos) << run.err;
  // A session filmed without the tracking camera, then a corrupt training image: an error
  // naming the folder / the file, and the model's previous appearance folder untouched.
  testing::TempDir other;
  fs::copy(s.session, other / "session", fs::copy_options::recursive);
  fs::remove_all(other / "session" / "tracking" / "teleconference");
  run = testing::RunPlavis("appearance build '" + (other / "session").string() + "' --model '" +
                           s.model.string() + "' --look teleconference --quiet");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("tracking/teleconference: no such folder"), std::string::npos) << run.err;
  fs::copy(s.session / "tracking" / "teleconference",
           other / "session" / "tracking" / "teleconference", fs::copy_options::recursive);
  const auto tracking = ReadTsv(other / "session" / "tracking" / "teleconference" / "visemes.tsv");
  testing::WriteText(other / "session" / "tracking" / "teleconference" / tracking[4].at("image"),
                     "not a png");
  const fs::path before = s.model / "appearance" / "teleconference" / "training.tsv";
  const bool existed = fs::exists(before);
  const auto time = existed ? fs::last_write_time(before) : fs::file_time_type{};
  run = testing::RunPlavis("appearance build '" + (other / "session").string() + "' --model '" +
                           s.model.string() + "' --look teleconference --quiet");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(tracking[4].at("image") + ": not a readable image"), std::string::npos)
      << run.err;
  EXPECT_EQ(fs::exists(before), existed);
  if (existed) {
    EXPECT_EQ(fs::last_write_time(before), time);
  }
}

}  // namespace
}  // namespace plavis::tracker
