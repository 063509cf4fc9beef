#include "tracker/model/shape_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json.h"
#include "tests/test_util.h"

namespace plavis::tracker {
namespace {

namespace fs = std::filesystem;
using plavis::testing::TempDir;
using plavis::testing::WriteText;

/// Two points, two parameters. X0 = LT (0, -2, -1), A (10, 20, 30); modes by hand.
ShapeModel TwoPoints() {
  std::vector<ModelPoint> points = {{"LT", {"LT"}}, {"A", {"bead", "left"}}};
  Eigen::VectorXd mean(6);
  mean << 0, -2, -1, 10, 20, 30;
  Eigen::MatrixXd modes(6, 2);
  modes << 0, 1,  //
      -3, 0,      //
      0, 0.5,     //
      1, 0,       //
      0, 0,       //
      0, -2;
  return ShapeModel(points, mean, modes, {"jaw1", "jaw2"});
}

/// Values that need all 17 significant digits, tiny and huge magnitudes, negative zero.
ShapeModel AwkwardNumbers() {
  std::vector<ModelPoint> points = {{"p0", {"lips", "upper_lip"}}, {"p.1", {}}, {"p2", {"x y"}}};
  Eigen::VectorXd mean(9);
  mean << 1.0 / 3, -M_PI, 0.1, 1e-300, -1.7976931348623157e308, 123456.789, -0.0, 2.5e-7, 7;
  Eigen::MatrixXd modes(9, 3);
  for (int i = 0; i < 9; ++i) {
    for (int k = 0; k < 3; ++k) modes(i, k) = std::sin(1.0 + i * 3 + k) / (k + 1.0) * std::exp(i);
  }
  return ShapeModel(points, mean, modes, {"a", "b", "c"});
}

bool Identical(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(ModelPoint, InGroup) {
  const ModelPoint p{"lip_outer_03", {"lips", "upper_lip"}};
  EXPECT_TRUE(p.InGroup("lips"));
  EXPECT_TRUE(p.InGroup("upper_lip"));
  EXPECT_FALSE(p.InGroup("lower_lip"));
  EXPECT_FALSE(p.InGroup("lip"));
}

TEST(ShapeModel, SynthesizesEquation1_11ByHand) {
  const ShapeModel model = TwoPoints();
  EXPECT_EQ(model.point_count(), 2);
  EXPECT_EQ(model.PointIndex("A"), 1);
  EXPECT_EQ(model.PointIndex("LT"), 0);
  EXPECT_EQ(model.PointIndex("B"), -1);
  // α = (2, -1): LT = (0, -2, -1) + 2 (0, -3, 0) - (1, 0, 0.5) = (-1, -8, -1.5);
  // A = (10, 20, 30) + 2 (1, 0, 0) - (0, 0, -2) = (12, 20, 32).
  const Eigen::VectorXd x = model.Synthesize(Eigen::Vector2d(2, -1));
  Eigen::VectorXd expected(6);
  expected << -1, -8, -1.5, 12, 20, 32;
  EXPECT_TRUE(plavis::testing::MatrixNear(x, expected, 1e-15));
  const Eigen::Matrix3Xd points = model.SynthesizePoints(Eigen::Vector2d(2, -1));
  ASSERT_EQ(points.cols(), 2);
  EXPECT_EQ(points(1, 0), -8);
  EXPECT_EQ(points(2, 1), 32);
  EXPECT_TRUE(Identical(model.SynthesizePoints(Eigen::Vector2d::Zero()),
                        Eigen::Map<const Eigen::Matrix3Xd>(model.mean().data(), 3, 2)));
  EXPECT_THROW(model.Synthesize(Eigen::Vector3d::Zero()), core::InputError);
}

TEST(ShapeModel, RejectsInconsistentParts) {
  const std::vector<ModelPoint> points = {{"a", {}}, {"b", {}}};
  const Eigen::MatrixXd modes = Eigen::MatrixXd::Zero(6, 1);
  EXPECT_NE(MessageOf([&] {
              ShapeModel(points, Eigen::VectorXd::Zero(5), modes, {"p"});
            }).find("mean has 5 values for 2 points"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] {
              ShapeModel(points, Eigen::VectorXd::Zero(6), Eigen::MatrixXd::Zero(6, 2), {"p"});
            }).find("modes are 6 x 2, expected 6 x 1"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] {
              ShapeModel({{"a", {}}, {"a", {}}}, Eigen::VectorXd::Zero(6), modes, {"p"});
            }).find("'a' appears twice"),
            std::string::npos);
  EXPECT_THROW(ShapeModel(points, Eigen::VectorXd::Zero(6), modes, {"p\tq"}), core::InputError);
  EXPECT_THROW(ShapeModel({}, Eigen::VectorXd(), Eigen::MatrixXd(), {}), core::InputError);
  Eigen::VectorXd nan_mean = Eigen::VectorXd::Zero(6);
  nan_mean(4) = std::nan("");
  EXPECT_NE(MessageOf([&] {
              ShapeModel(points, nan_mean, modes, {"p"});
            }).find("mean of b.y is not finite"),
            std::string::npos);
}

TEST(ShapeModelFolder, RoundTripIsExact) {
  TempDir dir;
  const ShapeModel model = AwkwardNumbers();
  SaveShapeModel(model, dir / "model");
  const ShapeModel back = LoadShapeModel(dir / "model");
  EXPECT_TRUE(Identical(back.mean(), model.mean()));
  EXPECT_TRUE(Identical(back.modes(), model.modes()));
  EXPECT_EQ(back.parameter_names(), model.parameter_names());
  ASSERT_EQ(back.point_count(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(back.points()[i].name, model.points()[i].name);
    EXPECT_EQ(back.points()[i].groups, model.points()[i].groups);
  }
  EXPECT_TRUE(std::signbit(back.mean()(6)));  // −0 survives
  // Only the model folder is left: the staging folder was renamed into place.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(ShapeModelFolder, WritesTheDocumentedFiles) {
  TempDir dir;
  SaveShapeModel(TwoPoints(), dir / "m");
  EXPECT_EQ(core::ReadFile(dir / "m" / "mean.tsv"),
            "name\tx\ty\tz\nLT\t0\t-2\t-1\nA\t10\t20\t30\n");
  EXPECT_EQ(core::ReadFile(dir / "m" / "modes.tsv"),
            "coordinate\tjaw1\tjaw2\n"
            "LT.x\t0\t1\nLT.y\t-3\t0\nLT.z\t0\t0.5\n"
            "A.x\t1\t0\nA.y\t0\t0\nA.z\t0\t-2\n");
  const auto json = core::Json::parse(core::ReadFile(dir / "m" / "model.json"));
  EXPECT_EQ(json["format"], "plavis-shape-model-1");
  EXPECT_EQ(json["units"], "mm");
  EXPECT_EQ(json["frame"],
            "skull: origin at the lower junction of the upper incisors, x to the speaker's left, "
            "y up, z out of the face");
  EXPECT_EQ(json["points"][1]["name"], "A");
  EXPECT_EQ(json["points"][1]["groups"], core::Json::parse(R"(["bead", "left"])"));
  EXPECT_EQ(json["parameters"], core::Json::parse(R"(["jaw1", "jaw2"])"));
  EXPECT_EQ(json["normalisation"],
            "parameters in units of their standard deviation over the training visemes");
  // Keys in the documented order.
  std::vector<std::string> keys;
  for (const auto& [key, value] : json.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"format", "units", "frame", "points", "parameters",
                                            "normalisation"}));
}

TEST(ShapeModelFolder, SavingAgainReplacesTheFolder) {
  TempDir dir;
  SaveShapeModel(AwkwardNumbers(), dir / "m");
  WriteText(dir / "m" / "stale.txt", "old");
  SaveShapeModel(TwoPoints(), dir / "m");
  EXPECT_FALSE(fs::exists(dir / "m" / "stale.txt"));
  EXPECT_EQ(LoadShapeModel(dir / "m").parameter_names(),
            (std::vector<std::string>{"jaw1", "jaw2"}));
}

/// Saves TwoPoints, replaces `file`'s content by `edit(content)`, returns the loader's message.
std::string LoadEdited(const std::string& file, const std::function<std::string(std::string)>& edit,
                       fs::path* where) {
  const TempDir tmp;
  const fs::path dir = tmp / "model";
  SaveShapeModel(TwoPoints(), dir);
  WriteText(dir / file, edit(core::ReadFile(dir / file)));
  *where = dir / file;
  return MessageOf([&] { LoadShapeModel(dir); });
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

TEST(ShapeModelFolder, CorruptTablesGiveTheFileLineAndColumn) {
  fs::path file;
  // mean.tsv line 3 (point A), column y.
  std::string m = LoadEdited(
      "mean.tsv", [](std::string t) { return Replace(t, "A\t10\t20", "A\t10\tabc"); }, &file);
  EXPECT_NE(m.find(file.string() + ":3: column 'y': 'abc' is not a finite number"),
            std::string::npos)
      << m;
  m = LoadEdited(
      "mean.tsv", [](std::string t) { return Replace(t, "\t-2\t", "\tnan\t"); }, &file);
  EXPECT_NE(m.find(file.string() + ":2: column 'y'"), std::string::npos) << m;
  m = LoadEdited(
      "mean.tsv", [](std::string t) { return Replace(t, "\nA\t", "\nB\t"); }, &file);
  EXPECT_NE(m.find(file.string() + ":3: column 'name': 'B' where model.json gives 'A'"),
            std::string::npos)
      << m;
  m = LoadEdited(
      "mean.tsv", [](std::string t) { return Replace(t, "name\tx", "point\tx"); }, &file);
  EXPECT_NE(m.find(file.string() + ":1: header"), std::string::npos) << m;
  m = LoadEdited(
      "mean.tsv", [](std::string t) { return Replace(t, "A\t10\t20\t30\n", ""); }, &file);
  EXPECT_NE(m.find(file.string() + ":2: 1 rows, model.json needs 2 (first missing: 'A')"),
            std::string::npos)
      << m;
  m = LoadEdited(
      "mean.tsv", [](std::string t) { return t + "C\t1\t2\t3\n"; }, &file);
  EXPECT_NE(m.find(file.string() + ":4: extra row"), std::string::npos) << m;
  // modes.tsv: a short row, a swapped coordinate, a renamed parameter.
  m = LoadEdited(
      "modes.tsv", [](std::string t) { return Replace(t, "LT.z\t0\t0.5", "LT.z\t0"); }, &file);
  EXPECT_NE(m.find(file.string() + ":4: 2 fields, expected 3"), std::string::npos) << m;
  m = LoadEdited(
      "modes.tsv", [](std::string t) { return Replace(t, "A.x\t", "A.y\t"); }, &file);
  EXPECT_NE(m.find(file.string() + ":5: column 'coordinate': 'A.y' where model.json gives 'A.x'"),
            std::string::npos)
      << m;
  m = LoadEdited(
      "modes.tsv", [](std::string t) { return Replace(t, "\tjaw2\n", "\tlips1\n"); }, &file);
  EXPECT_NE(m.find(file.string() + ":1: header does not match model.json"), std::string::npos) << m;
}

TEST(ShapeModelFolder, CorruptModelJsonIsNamed) {
  fs::path file;
  std::string m = LoadEdited(
      "model.json",
      [](std::string t) { return Replace(t, "plavis-shape-model-1", "plavis-shape-model-9"); },
      &file);
  EXPECT_NE(m.find(file.string() + ": format 'plavis-shape-model-9' is not supported"),
            std::string::npos)
      << m;
  m = LoadEdited(
      "model.json",
      [](std::string t) { return Replace(t, "\"units\": \"mm\"", "\"units\": \"cm\""); }, &file);
  EXPECT_NE(m.find(file.string() + ": units 'cm'"), std::string::npos) << m;
  // A syntax error on the fourth line of the file.
  m = LoadEdited(
      "model.json", [](std::string t) { return Replace(t, "\"frame\":", "\"frame\" "); }, &file);
  EXPECT_NE(m.find(file.string() + ":4: invalid JSON"), std::string::npos) << m;
  m = LoadEdited(
      "model.json", [](std::string t) { return Replace(t, "\"name\": \"A\"", "\"name\": 7"); },
      &file);
  EXPECT_NE(m.find(file.string() + ": points[1]: 'name' is not a string"), std::string::npos) << m;
  m = LoadEdited(
      "model.json", [](std::string t) { return Replace(t, "\"name\": \"A\"", "\"name\": \"LT\""); },
      &file);
  EXPECT_NE(m.find(file.string() + ": point name 'LT' appears twice"), std::string::npos) << m;
  TempDir dir;
  EXPECT_NE(MessageOf([&] { LoadShapeModel(dir / "nowhere"); }).find("nowhere"), std::string::npos);
  SaveShapeModel(TwoPoints(), dir / "m");
  fs::remove(dir / "m" / "modes.tsv");
  EXPECT_NE(MessageOf([&] {
              LoadShapeModel(dir / "m");
            }).find((dir / "m" / "modes.tsv").string() + ": missing file"),
            std::string::npos);
}

}  // namespace
}  // namespace plavis::tracker
