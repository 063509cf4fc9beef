// Tests of the appearance models' files (tracker/appearance/appearance_model.h): exact round
// trips, Predict (eq. 2.2, 2.9), loader errors naming file and line; and the held-out split.

#include "tracker/appearance/appearance_model.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>

#include "core/error.h"
#include "tests/test_util.h"
#include "tracker/appearance/training_set.h"

namespace plavis::tracker {
namespace {

/// Four points forming a square (z = 0) and one more, 7 parameters of zero modes.
ShapeModel Square() {
  std::vector<ModelPoint> points;
  Eigen::VectorXd mean(15);
  mean << 0, 0, 0, 10, 0, 0, 10, 10, 0, 0, 10, 0, 5, 5, -3;
  for (int i = 0; i < 5; ++i) points.push_back({"p" + std::to_string(i), {}});
  return ShapeModel(points, mean, Eigen::MatrixXd::Zero(15, 7), kParameterNames);
}

TextureModel SomeTexture(const ShapeModel& shape, AppearanceKind kind) {
  TextureModel m;
  m.kind = kind;
  m.look = "beads";
  m.parameters = kParameterNames;
  m.reference_viseme = "a";
  m.space = BuildTextureSpace(shape, FaceMesh{{{0, 1, 2}, {0, 2, 3}}});
  m.sampling = TextureSampling::kBilinear;
  const int n = 3 * m.space.texel_count();
  m.t0 = Eigen::VectorXf::LinSpaced(n, 0.1f, 254.9f);
  m.t0(0) = 1e-30f;  // values whose shortest text is long or tiny
  m.t0(1) = 1.f / 3.f;
  if (kind == AppearanceKind::kTexLin) {
    m.mt = Eigen::MatrixXf::Random(n, 7) * 12.345f;
    m.mt(5, 2) = -std::numeric_limits<float>::max();
  } else {
    m.mt.resize(n, 0);
  }
  m.valid.assign(m.space.texel_count(), 1);
  m.valid[3] = 0;
  return m;
}

TEST(AppearanceModelFiles, TextureRoundTripIsExact) {
  const ShapeModel shape = Square();
  testing::TempDir dir;
  for (const auto kind : {AppearanceKind::kTexLin, AppearanceKind::kTexCst}) {
    const TextureModel m = SomeTexture(shape, kind);
    SaveTextureModel(m, dir / AppearanceKindName(kind));
    const TextureModel r = LoadTextureModel(dir / AppearanceKindName(kind), shape);
    EXPECT_EQ(r.kind, kind);
    EXPECT_EQ(r.look, "beads");
    EXPECT_EQ(r.reference_viseme, "a");
    EXPECT_EQ(r.sampling, TextureSampling::kBilinear);
    EXPECT_EQ(r.valid, m.valid);
    EXPECT_EQ(r.space.col, m.space.col);
    EXPECT_EQ(r.space.row, m.space.row);
    EXPECT_EQ(r.space.triangle, m.space.triangle);
    EXPECT_EQ(r.space.triangle_begin, m.space.triangle_begin);
    EXPECT_EQ(r.space.triangles, m.space.triangles);
    EXPECT_EQ(r.space.weights, m.space.weights);  // bit-exact floats
    EXPECT_EQ(r.space.width, m.space.width);
    EXPECT_EQ(r.space.x0, m.space.x0);
    EXPECT_TRUE(r.t0 == m.t0);
    ASSERT_EQ(r.mt.cols(), m.mt.cols());
    EXPECT_TRUE(r.mt == m.mt);
  }
}

TEST(AppearanceModelFiles, PredictIsEquation22) {
  // T = T0 + M_T α: with α = e_3 (lips3 = 1) T = T0 + column 3; tex_cst ignores α.
  const ShapeModel shape = Square();
  const TextureModel lin = SomeTexture(shape, AppearanceKind::kTexLin);
  const TextureModel cst = SomeTexture(shape, AppearanceKind::kTexCst);
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(7);
  alpha(3) = 1;
  alpha(0) = -2;
  std::vector<float> out(lin.t0.size());
  lin.Predict(alpha, out.data());
  for (Eigen::Index i = 0; i < lin.t0.size(); i += 17)
    EXPECT_FLOAT_EQ(out[i], lin.t0(i) + lin.mt(i, 3) - 2 * lin.mt(i, 0));
  cst.Predict(alpha, out.data());
  for (Eigen::Index i = 0; i < cst.t0.size(); i += 17) EXPECT_EQ(out[i], cst.t0(i));
}

LocalAppearanceModel SomeLocal(AppearanceKind kind) {
  LocalAppearanceModel m;
  m.kind = kind;
  m.look = "teleconference";
  m.parameters = kParameterNames;
  m.reference_viseme = "i";
  m.filter.sigma_px = 5.4174;
  m.px_per_mm = 3.000123;
  m.points = {4, 1};
  m.point_names = {"p4", "p1"};
  m.la0 = Eigen::VectorXf::LinSpaced(16, -40.5f, 77.25f);
  m.mla = kind == AppearanceKind::kLaLin ? Eigen::MatrixXf(Eigen::MatrixXf::Random(16, 7))
                                         : Eigen::MatrixXf(16, 0);
  return m;
}

TEST(AppearanceModelFiles, LocalRoundTripIsExactAndPredicts) {
  const ShapeModel shape = Square();
  testing::TempDir dir;
  for (const auto kind : {AppearanceKind::kLaLin, AppearanceKind::kLaCst}) {
    const LocalAppearanceModel m = SomeLocal(kind);
    SaveLocalAppearanceModel(m, dir / AppearanceKindName(kind));
    const LocalAppearanceModel r = LoadLocalAppearanceModel(dir / AppearanceKindName(kind), shape);
    EXPECT_EQ(r.kind, kind);
    EXPECT_EQ(r.points, m.points);
    EXPECT_EQ(r.point_names, m.point_names);
    EXPECT_EQ(r.filter.sigma_px, 5.4174);
    EXPECT_EQ(r.px_per_mm, 3.000123);
    EXPECT_TRUE(r.la0 == m.la0);
    EXPECT_TRUE(r.mla == m.mla);
    Eigen::VectorXd alpha = Eigen::VectorXd::Zero(7);
    alpha(6) = 0.5;
    std::vector<float> out(16);
    r.Predict(alpha, out.data());
    for (int i = 0; i < 16; ++i)
      EXPECT_FLOAT_EQ(out[i], m.la0(i) + (m.mla.cols() ? 0.5f * m.mla(i, 6) : 0.f));
  }
}

std::string Read(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Replaces the first occurrence of `from` in a file.
void Edit(const std::filesystem::path& p, const std::string& from, const std::string& to) {
  std::string text = Read(p);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  testing::WriteText(p, text);
}

std::string LoadError(const std::function<void()>& load) {
  try {
    load();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AppearanceModelFiles, LoaderErrorsNameFileAndLine) {
  const ShapeModel shape = Square();
  testing::TempDir dir;
  const auto tex = dir / "tex_lin";
  const auto la = dir / "la_lin";
  const auto reload = [&] {
    SaveTextureModel(SomeTexture(shape, AppearanceKind::kTexLin), tex);
    SaveLocalAppearanceModel(SomeLocal(AppearanceKind::kLaLin), la);
  };
  reload();
  // Line 3 of texels.tsv is the second texel: a vertex index beyond the model's 5 points.
  {
    std::string text = Read(tex / "texels.tsv");
    const auto line3 = text.find('\n', text.find('\n') + 1) + 1;
    const auto tab2 = text.find('\t', text.find('\t', line3) + 1) + 1;
    text.replace(tab2, text.find('\t', tab2) - tab2, "9");
    testing::WriteText(tex / "texels.tsv", text);
  }
  EXPECT_NE(LoadError([&] { LoadTextureModel(tex, shape); }).find("texels.tsv:3: column 'i'"),
            std::string::npos)
      << LoadError([&] { LoadTextureModel(tex, shape); });
  reload();
  Edit(tex / "appearance.json", "\"sampling\": \"bilinear\"", "\"sampling\": \"cubic\"");
  EXPECT_NE(LoadError([&] { LoadTextureModel(tex, shape); }).find("texture.sampling"),
            std::string::npos);
  reload();
  testing::WriteText(tex / "texture.f32", "abc");
  EXPECT_NE(LoadError([&] { LoadTextureModel(tex, shape); }).find("texture.f32: 3 bytes"),
            std::string::npos);
  // descriptors.tsv line 4 (the third component of point p4) named as another component.
  Edit(la / "descriptors.tsv", "Cb_G0", "Cb_Gx");
  EXPECT_NE(LoadError([&] {
              LoadLocalAppearanceModel(la, shape);
            }).find("descriptors.tsv:4: column 'component'"),
            std::string::npos)
      << LoadError([&] { LoadLocalAppearanceModel(la, shape); });
  reload();
  Edit(la / "descriptors.tsv", "p4\t4", "p3\t4");
  EXPECT_NE(LoadError([&] { LoadLocalAppearanceModel(la, shape); }).find("descriptors.tsv:2"),
            std::string::npos);
  reload();
  Edit(la / "appearance.json", "\"lar1\"", "\"lar2\"");
  EXPECT_NE(LoadError([&] { LoadLocalAppearanceModel(la, shape); }).find("field 'parameters'"),
            std::string::npos);
  // A model folder without the kind names the folder and the command.
  const std::string missing =
      LoadError([&] { AppearanceModelDir(dir.path(), "beads", AppearanceKind::kLaCst); });
  EXPECT_NE(missing.find("la_cst"), std::string::npos);
  EXPECT_NE(missing.find("plavis appearance build"), std::string::npos);
  EXPECT_THROW(ParseAppearanceKind("tex", "--kinds"), core::InputError);
}

TEST(TrainingSplit, EveryFifthVisemeFromTheThird) {
  // 68 visemes, reference 0: positions 2, 7, …, 67 (14 = round(0.2 × 68)).
  TrainingSetOptions o;
  std::vector<bool> test = HeldOutVisemes(68, 0, o);
  std::vector<int> held;
  for (int v = 0; v < 68; ++v) {
    if (test[v]) held.push_back(v);
  }
  std::vector<int> expected;
  for (int v = 2; v < 68; v += 5) expected.push_back(v);
  EXPECT_EQ(held, expected);
  // The reference at 7: 8 is held out instead.
  test = HeldOutVisemes(68, 7, o);
  EXPECT_FALSE(test[7]);
  EXPECT_TRUE(test[8]);
  EXPECT_EQ(std::count(test.begin(), test.end(), true), 14);
  // 10 visemes: 2 held out, 2 and 7.
  test = HeldOutVisemes(10, 0, o);
  EXPECT_EQ(std::count(test.begin(), test.end(), true), 2);
  EXPECT_TRUE(test[2] && test[7]);
  // 4 visemes, 60 %: round(2.4) = 2 but two must be trained on (the reference and one more).
  o.test_fraction = 0.6;
  test = HeldOutVisemes(4, 0, o);
  EXPECT_EQ(std::count(test.begin(), test.end(), true), 2);
  EXPECT_FALSE(test[0]);
}

}  // namespace
}  // namespace plavis::tracker
