// The texture models of section 2.2 (tex_lin, tex_cst) with their diagnostics.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "analysis/plot.h"
#include "core/error.h"
#include "core/progress.h"
#include "tracker/appearance/appearance_figures.h"
#include "tracker/appearance/appearance_statistics.h"
#include "tracker/appearance/appearance_training.h"

namespace plavis::tracker {
using core::Json;

Eigen::MatrixXd TrainingAlphas(const TrainingSet& set, const std::vector<int>& rows) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), set.visemes[0].inversion.alpha.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    a.row(static_cast<Eigen::Index>(i)) = set.visemes[rows[i]].inversion.alpha.transpose();
  return a;
}

Eigen::MatrixXd RegressionDesign(const Eigen::MatrixXd& alpha) {
  Eigen::MatrixXd x(alpha.rows(), alpha.cols() + 1);
  x.col(0).setOnes();
  x.rightCols(alpha.cols()) = alpha;
  return x;
}

double FiniteMedian(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return analysis::plot::Quantile(v, 0.5);
}

namespace {

bool Wants(const AppearanceBuildOptions& o, AppearanceKind k) {
  return std::find(o.kinds.begin(), o.kinds.end(), k) != o.kinds.end();
}

/// Every training image warped into texture space: n × 3m values, presence per channel.
struct TextureData {
  Eigen::MatrixXf y;
  PresenceMask present;
  double sample_us = 0;  ///< mean time of one SampleTexture call
};

TextureData WarpAll(const TrainingSet& set, const std::vector<cv::Mat>& images,
                    const ShapeModel& shape, const TextureSpace& space, TextureSampling sampling,
                    bool quiet) {
  const int n = static_cast<int>(set.visemes.size()), m = space.texel_count();
  TextureData d{Eigen::MatrixXf(n, 3 * m), PresenceMask(n, 3 * m), 0};
  TextureSampler sampler(space, sampling);
  std::vector<float> rgb(3 * static_cast<std::size_t>(m));
  std::vector<std::uint8_t> mask(m);
  core::Progress progress("warping into texture space", n, quiet);
  double seconds = 0;
  for (int v = 0; v < n; ++v) {
    const Inversion& inv = set.visemes[v].inversion;
    const Eigen::Matrix3Xd points = shape.SynthesizePoints(inv.alpha);
    const auto start = std::chrono::steady_clock::now();
    sampler.SampleTexture(images[v], points, set.camera.P, inv.pose, rgb.data(), mask.data());
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    d.y.row(v) = Eigen::Map<const Eigen::RowVectorXf>(rgb.data(), 3 * m);
    for (int t = 0; t < m; ++t) {
      for (int c = 0; c < 3; ++c) d.present(v, 3 * t + c) = mask[t];
    }
    progress.Update(v + 1);
  }
  progress.Finish();
  d.sample_us = 1e6 * seconds / n;
  return d;
}

Json Table(const VarianceTable& t, const std::vector<std::string>& names) {
  Json j = Json::object();
  for (std::size_t k = 0; k < names.size(); ++k) j[names[k]] = t.per_parameter_percent[k];
  j["cumulative"] = t.cumulative_percent;
  return j;
}

/// FitRobustRegression over blocks of texel channels, with a progress bar.
RobustRegressionResult FitInBlocks(const Eigen::MatrixXd& x, const Eigen::MatrixXf& y,
                                   const PresenceMask& present,
                                   const RobustRegressionOptions& options, bool quiet) {
  constexpr Eigen::Index kBlock = 3 * 1024;
  const Eigen::Index q = y.cols();
  RobustRegressionResult out{Eigen::MatrixXd(x.cols(), q), Eigen::Matrix<std::int32_t, 1, -1>(q),
                             Eigen::Matrix<std::int32_t, 1, -1>(q)};
  core::Progress progress("robust regression of the texels", q, quiet);
  for (Eigen::Index j = 0; j < q; j += kBlock) {
    const Eigen::Index n = std::min(kBlock, q - j);
    const RobustRegressionResult part =
        FitRobustRegression(x, y.middleCols(j, n), present.middleCols(j, n), options);
    out.beta.middleCols(j, n) = part.beta;
    out.iterations.segment(j, n) = part.iterations;
    out.samples.segment(j, n) = part.samples;
    progress.Update(j + n);
  }
  progress.Finish();
  return out;
}

using RowMajorF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// T(α) of every viseme (n × 3m).
Eigen::MatrixXf PredictAll(const TrainingSet& set, const TextureModel& model) {
  RowMajorF out(static_cast<Eigen::Index>(set.visemes.size()), model.t0.size());
  for (std::size_t v = 0; v < set.visemes.size(); ++v)
    model.Predict(set.visemes[v].inversion.alpha, out.row(static_cast<Eigen::Index>(v)).data());
  return out;
}

}  // namespace

Json ResidualRmsReport(const TrainingSet& set, const Eigen::MatrixXf& y,
                       const PresenceMask& present, const Eigen::MatrixXf& lin,
                       const Eigen::MatrixXf& cst, const std::vector<std::uint8_t>& use,
                       const ResidualFigure& figure, AppearanceBuild* out) {
  Eigen::RowVectorXf mean(y.cols());
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    double sum = 0;
    int count = 0;
    for (const int v : set.train) {
      if (present(v, j)) sum += y(v, j), ++count;
    }
    mean(j) = count > 0 ? static_cast<float>(sum / count) : 0.f;
  }
  const std::vector<double> before = RmsPerSample(y, present, mean, use);
  const std::vector<double> after_lin = RmsPerSample(y, present, lin, use);
  const std::vector<double> after_cst = RmsPerSample(y, present, cst, use);
  Json visemes = Json::object();
  std::vector<std::vector<double>> box(4);
  for (std::size_t v = 0; v < set.visemes.size(); ++v) {
    const bool test = set.visemes[v].test;
    visemes[set.visemes[v].name] = {{"split", test ? "test" : "train"},
                                    {"data_minus_mean", before[v]},
                                    {figure.lin, after_lin[v]},
                                    {figure.cst, after_cst[v]}};
    box[test ? 2 : 0].push_back(before[v]);
    box[test ? 3 : 1].push_back(after_lin[v]);
  }
  analysis::plot::BoxPlot plot;
  plot.title = figure.title;
  plot.y_label = figure.y_label;
  plot.categories = {"train: data − mean", "train: " + figure.lin + " residual",
                     "test: data − mean", "test: " + figure.lin + " residual"};
  plot.values = box;
  if (box[2].empty()) plot.categories.resize(2), plot.values.resize(2);
  out->svg.emplace_back(figure.file, analysis::plot::RenderBoxPlot(plot));
  return {{"visemes", visemes},
          {"median",
           {{"train_data_minus_mean", FiniteMedian(box[0])},
            {"train_" + figure.lin, FiniteMedian(box[1])},
            {"test_data_minus_mean", FiniteMedian(box[2])},
            {"test_" + figure.lin, FiniteMedian(box[3])}}}};
}

namespace {

/// Fig. 2.5: per texel, the training data's variance and the residual variance after
/// tex_lin (summed over R, G, B), on one grey scale (white = the 99th percentile of the data's).
core::Image VarianceFigure(const TrainingSet& set, const TextureData& data,
                           const TextureModel& lin) {
  const int m = lin.space.texel_count();
  const Eigen::MatrixXf predicted = PredictAll(set, lin);
  std::vector<double> before(m, 0), after(m, 0);
  for (int t = 0; t < m; ++t) {
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index j = 3 * t + c;
      double sum = 0, sum2 = 0, res2 = 0;
      int count = 0;
      for (const int v : set.train) {
        if (!data.present(v, j)) continue;
        const double y = data.y(v, j);
        sum += y, sum2 += y * y, res2 += (y - predicted(v, j)) * (y - predicted(v, j)), ++count;
      }
      if (count == 0) continue;
      before[t] += sum2 / count - (sum / count) * (sum / count);
      after[t] += res2 / count;
    }
  }
  std::vector<double> sorted;
  for (int t = 0; t < m; ++t) {
    if (lin.valid[t]) sorted.push_back(before[t]);
  }
  std::sort(sorted.begin(), sorted.end());
  const double top = sorted.empty() ? 1 : analysis::plot::Quantile(sorted, 0.99);
  return Tile({ScalarTextureImage(lin.space, before, lin.valid, top, 2),
               ScalarTextureImage(lin.space, after, lin.valid, top, 2)},
              2);
}

/// Fig. 2.1 (an image and its texture), 2.3 (eigen-visemes), 2.5, 2.7 (T0 and the modes).
void TextureFigures(const TrainingSet& set, const std::vector<cv::Mat>& images,
                    const TextureData& data, const TextureModel& lin, const TextureModel& cst,
                    const EigenVisemes& eigen, AppearanceBuild* out) {
  const TextureSpace& space = lin.space;
  const int m = space.texel_count();
  int example = 0;
  for (std::size_t v = 0; v < set.visemes.size(); ++v) {
    if (set.visemes[v].name == "a") example = static_cast<int>(v);
  }
  const Eigen::RowVectorXf texture = data.y.row(example);
  std::vector<std::uint8_t> shown(m);
  for (int t = 0; t < m; ++t) shown[t] = data.present(example, 3 * t);
  out->png.emplace_back(
      "fig2.1-warp.png",
      Tile({FromBgr(images[example]), TextureImage(space, texture.data(), shown, 2)}, 2));
  std::vector<core::Image> tiles;
  for (Eigen::Index k = 0; k < eigen.directions.cols(); ++k)
    tiles.push_back(SignedTextureImage(space, eigen.directions.col(k).data(), lin.valid, 2));
  if (!tiles.empty()) out->png.emplace_back("fig2.3-eigenvisemes.png", Tile(tiles, 5));
  out->png.emplace_back("fig2.5-texture-variance.png", VarianceFigure(set, data, lin));
  tiles = {TextureImage(space, lin.t0.data(), lin.valid, 2)};
  for (Eigen::Index k = 0; k < lin.mt.cols(); ++k)
    tiles.push_back(SignedTextureImage(space, lin.mt.col(k).data(), lin.valid, 2));
  out->png.emplace_back("fig2.7-tex-lin.png", Tile(tiles, 4));
  out->png.emplace_back("tex-cst.png", TextureImage(space, cst.t0.data(), cst.valid, 2));
}

}  // namespace

namespace {

/// The texels seen in enough training images (at least one).
std::vector<std::uint8_t> ValidTexels(const PresenceMask& p_train, int m, std::size_t train,
                                      const AppearanceBuildOptions& options) {
  const int needed = static_cast<int>(std::ceil(options.min_present_fraction * train));
  std::vector<std::uint8_t> valid(m);
  for (int t = 0; t < m; ++t)
    valid[t] = p_train.col(3 * t).cast<int>().sum() >= std::max(needed, 1);
  return valid;
}

/// tex_lin: T0 and M_T from the regression of eq. 2.2.
TextureModel LinearTextureModel(const TrainingSet& set, const ShapeModel& shape,
                                const TextureSpace& space, const std::vector<std::uint8_t>& valid,
                                const RobustRegressionResult& fit,
                                const AppearanceBuildOptions& options) {
  TextureModel lin;
  lin.kind = AppearanceKind::kTexLin;
  lin.look = set.look;
  lin.parameters = shape.parameter_names();
  lin.reference_viseme = set.visemes[set.reference].name;
  lin.space = space;
  lin.sampling = options.texture_sampling;
  lin.valid = valid;
  lin.t0 = fit.beta.row(0).transpose().cast<float>();
  lin.mt = fit.beta.bottomRows(fit.beta.rows() - 1).transpose().cast<float>();
  return lin;
}

/// tex_cst: the reference image's texture (section 2.4), not the mean.
TextureModel ConstantTextureModel(const TextureModel& lin, const TrainingSet& set,
                                  const TextureData& data) {
  const int m = lin.space.texel_count();
  TextureModel cst = lin;
  cst.kind = AppearanceKind::kTexCst;
  cst.mt.resize(3 * m, 0);
  cst.t0 = data.y.row(set.reference).transpose();
  for (int t = 0; t < m; ++t) cst.valid[t] = data.present(set.reference, 3 * t);
  return cst;
}

/// The report's figures of the texture space, the fit, table 2.1 (eigen-visemes) and table 2.2
/// (train and test).
Json TextureReport(const TrainingSet& set, const ShapeModel& shape, const TextureSpace& space,
                   const TextureData& data, const std::vector<std::uint8_t>& valid,
                   const std::vector<std::uint8_t>& valid_channels,
                   const RobustRegressionResult& fit, const EigenVisemes& eigen,
                   const VarianceTable& train_table, const AppearanceBuildOptions& options) {
  const auto& names = shape.parameter_names();
  Json report;
  report["texel_mm"] = space.texel_mm;
  report["grid"] = {space.width, space.height};
  report["texels"] = space.texel_count();
  report["triangles"] = space.triangles.size();
  report["valid_texels"] = std::count(valid.begin(), valid.end(), 1);
  report["sampling"] = TextureSamplingName(options.texture_sampling);
  report["sample_texture_us"] = data.sample_us;
  std::vector<int> iterations(fit.iterations.data(), fit.iterations.data() + fit.iterations.size());
  std::sort(iterations.begin(), iterations.end());
  report["irls_iterations"] = {{"median", iterations[iterations.size() / 2]},
                               {"max", iterations.back()}};
  report["eigen_visemes"] = {{"percent", eigen.percent},
                             {"cumulative_percent", eigen.cumulative_percent},
                             {"texel_channels_used", eigen.responses}};
  report["variance_explained"]["train"] = Table(train_table, names);
  if (!set.test.empty()) {
    report["variance_explained"]["test"] =
        Table(VarianceExplained(TrainingAlphas(set, set.test), data.y(set.test, Eigen::all),
                                data.present(set.test, Eigen::all), fit.beta, valid_channels),
              names);
  }
  return report;
}

}  // namespace

void TrainTextureModels(const TrainingSet& set, const std::vector<cv::Mat>& images,
                        const ShapeModel& shape, const FaceMesh& mesh,
                        const AppearanceBuildOptions& options, AppearanceBuild* out) {
  const bool want_lin = Wants(options, AppearanceKind::kTexLin);
  const bool want_cst = Wants(options, AppearanceKind::kTexCst);
  if (!want_lin && !want_cst) return;
  const TextureSpace space = BuildTextureSpace(shape, mesh, options.texture);
  const int m = space.texel_count();
  const TextureData data =
      WarpAll(set, images, shape, space, options.texture_sampling, options.quiet);
  const Eigen::MatrixXf y_train = data.y(set.train, Eigen::all);
  const PresenceMask p_train = data.present(set.train, Eigen::all);
  const Eigen::MatrixXd a_train = TrainingAlphas(set, set.train);
  const std::vector<std::uint8_t> valid = ValidTexels(p_train, m, set.train.size(), options);
  std::vector<std::uint8_t> valid_channels(3 * static_cast<std::size_t>(m));
  for (int t = 0; t < m; ++t)
    for (int c = 0; c < 3; ++c) valid_channels[3 * t + c] = valid[t];

  // tex_lin: eq. 2.2 by IRLS per texel and channel (footnote 16); tex_cst beside it.
  const RobustRegressionResult fit =
      FitInBlocks(RegressionDesign(a_train), y_train, p_train, options.regression, options.quiet);
  TextureModel lin = LinearTextureModel(set, shape, space, valid, fit, options);
  TextureModel cst = ConstantTextureModel(lin, set, data);

  // Diagnostics: table 2.1 (eigen-visemes), table 2.2 (train and test), fig. 2.6.
  const EigenVisemes eigen =
      PrincipalComponents(y_train, p_train, options.eigen_visemes, valid_channels);
  const VarianceTable train_table =
      VarianceExplained(a_train, y_train, p_train, fit.beta, valid_channels);
  Json report = TextureReport(set, shape, space, data, valid, valid_channels, fit, eigen,
                              train_table, options);
  report["residual_rms"] = ResidualRmsReport(
      set, data.y, data.present, PredictAll(set, lin), PredictAll(set, cst), valid_channels,
      {"tex_lin", "tex_cst", "RMS of the texture per viseme (fig. 2.6)",
       "RMS over the texel channels (0-255)", "fig2.6-texture-rms.svg"},
      out);
  TextureFigures(set, images, data, lin, cst, eigen, out);
  out->report["texture"] = std::move(report);
  if (want_lin) out->tex_lin = std::move(lin);
  if (want_cst) out->tex_cst = std::move(cst);
}

}  // namespace plavis::tracker
