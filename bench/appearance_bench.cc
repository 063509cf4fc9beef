// The appearance models' per-frame and per-evaluation pieces (tracker/appearance), one thread,
// on the virtual speaker's 384 × 576 natural frames: warping the image into texture space
// (SampleTexture), synthesising a texture (TextureModel::Predict), filtering a frame over the
// face (FilterFrame), sampling the descriptors (SampleDescriptors) and synthesising them
// (LocalAppearanceModel::Predict); one evaluation of the tracker's texture cost
// (TextureCost). The figures of docs/APPEARANCE.md and docs/BENCHMARKS.md.
#include <benchmark/benchmark.h>

#include <memory>

#include "corpora/speaker/recording_session.h"
#include "corpora/speaker/speaker_video.h"
#include "corpora/speaker/virtual_speaker.h"
#include "stimuli/render/renderer.h"
#include "tracker/appearance/appearance_model.h"
#include "tracker/appearance/gaussian_filters.h"
#include "tracker/appearance/texture_space.h"
#include "tracker/build/model_builder.h"
#include "tracker/model/face_mesh.h"
#include "tracker/track/frame_cost.h"

namespace {

using namespace plavis;

/// The virtual speaker's model, and its rest posture filmed in both looks (BGR).
struct Lab {
  speaker::VirtualSpeaker person;
  std::unique_ptr<tracker::ShapeModel> model;
  tracker::FaceMesh mesh;
  cv::Mat frames[2];
  tracker::Camera cameras[2];
  Lab() {
    const auto dir = std::filesystem::temp_directory_path() / "plavis-appearance-bench";
    std::filesystem::remove_all(dir);
    speaker::RecordSession(person, speaker::StudioOptions{}, dir, true);
    tracker::BuildOptions options;
    options.quiet = true;
    model = std::make_unique<tracker::ShapeModel>(
        tracker::BuildModel(tracker::ReadSession(dir), options).pca.model);
    mesh = tracker::BuildFaceMesh(*model);
    std::filesystem::remove_all(dir);
    for (int look = 0; look < 2; ++look) {
      speaker::NaturalOptions o;
      o.look = look == 0 ? speaker::NaturalOptions::Look::kBeads
                         : speaker::NaturalOptions::Look::kTeleconference;
      speaker::NaturalFilm film(person, o);
      const core::Image image = film.Frame(person.Articulate(speaker::Controls{}), 0);
      frames[look].create(image.height, image.width, CV_8UC3);
      for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
          const core::Rgb c = image.at(x, y);
          frames[look].at<cv::Vec3b>(y, x) = {c.b, c.g, c.r};
        }
      }
      cameras[look] = stimuli::ViewCamera(film.view());
    }
  }
};
Lab& TheLab() {
  static Lab lab;
  return lab;
}

/// α of evaluation k: a small walk around the neutral posture.
Eigen::VectorXd Alpha(int k) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
  for (int i = 0; i < 7; ++i) a[i] = 0.5 * std::sin(0.37 * k + i);
  return a;
}

tracker::TextureSpace Space(double texel_mm) {
  tracker::TextureSpaceOptions o;
  o.texel_mm = texel_mm;
  return tracker::BuildTextureSpace(*TheLab().model, TheLab().mesh, o);
}

/// One cost evaluation's texture read: X(α) (eq. 1.11), then SampleTexture. Args: texel size
/// in 1/100 mm, sampling (0 nearest, 1 bilinear).
void BM_SampleTexture(benchmark::State& state) {
  Lab& lab = TheLab();
  const tracker::TextureSpace space = Space(state.range(0) / 100.0);
  tracker::TextureSampler sampler(space, state.range(1) == 0 ? tracker::TextureSampling::kNearest
                                                             : tracker::TextureSampling::kBilinear);
  std::vector<float> rgb(3 * space.texel_count());
  std::vector<std::uint8_t> mask(space.texel_count());
  Eigen::Matrix3Xd points;
  int k = 0, support = 0;
  for (auto _ : state) {
    points = lab.model->SynthesizePoints(Alpha(k++));
    support =
        sampler.SampleTexture(lab.frames[0], points, lab.cameras[0].P, {}, rgb.data(), mask.data());
    benchmark::DoNotOptimize(rgb.data());
  }
  state.counters["texels"] = space.texel_count();
  state.counters["support"] = support;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SampleTexture)
    ->Args({75, 0})
    ->Args({100, 0})
    ->Args({100, 1})
    ->Args({150, 0})
    ->ArgNames({"texel_cmm", "bilinear"})
    ->Unit(benchmark::kMicrosecond);

/// T0 + M_T α (eq. 2.2) over every texel.
void BM_TexturePredict(benchmark::State& state) {
  tracker::TextureModel model;
  model.space = Space(state.range(0) / 100.0);
  const Eigen::Index n = 3 * model.space.texel_count();
  model.t0 = Eigen::VectorXf::Constant(n, 128);
  model.mt = Eigen::MatrixXf::Random(n, 7);
  std::vector<float> out(n);
  int k = 0;
  for (auto _ : state) {
    model.Predict(Alpha(k++), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TexturePredict)
    ->Arg(75)
    ->Arg(100)
    ->Arg(150)
    ->ArgNames({"texel_cmm"})
    ->Unit(benchmark::kMicrosecond);

/// One evaluation of the tracker's texture cost ε(p) (tracker/track/frame_cost.h: X(α), the
/// texels' projection, the image read under them, T(α) and the normalised residual summed)
/// with a tex_lin model of 7 random modes. Args: texel size in 1/100 mm, sampling (0 nearest,
/// 1 bilinear), normalisation (0 per texel, the thesis's; 1 one mean over the face, two passes).
void BM_TextureCost(benchmark::State& state) {
  Lab& lab = TheLab();
  tracker::TextureModel model;
  model.parameters = lab.model->parameter_names();
  model.space = Space(state.range(0) / 100.0);
  const Eigen::Index n = 3 * model.space.texel_count();
  model.valid.assign(model.space.texel_count(), 1);
  model.t0 = Eigen::VectorXf::Constant(n, 128);
  model.mt = Eigen::MatrixXf::Random(n, 7);
  tracker::TextureCost cost(*lab.model, model, lab.cameras[0].P, tracker::ParameterLayout{7, false},
                            state.range(1) == 0 ? tracker::TextureSampling::kNearest
                                                : tracker::TextureSampling::kBilinear,
                            tracker::PenaltyOptions{},
                            state.range(2) == 0 ? tracker::TextureNormalisation::kTexel
                                                : tracker::TextureNormalisation::kFace);
  cost.SetFrame(&lab.frames[0]);
  int k = 0;
  for (auto _ : state) {
    const Eigen::VectorXd alpha = Alpha(k++);
    benchmark::DoNotOptimize(cost(alpha.data()));
  }
  state.counters["texels"] = model.space.texel_count();
  state.counters["residual"] = static_cast<double>(cost.residual_size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TextureCost)
    ->Args({100, 0, 0})
    ->Args({100, 1, 0})
    ->Args({100, 0, 1})
    ->Args({100, 1, 1})
    ->ArgNames({"texel_cmm", "bilinear", "face"})
    ->Unit(benchmark::kMicrosecond);

/// One frame filtered over the face's box (the bounding box of the model's projected points).
/// Arg: look (0 beads, σ0 = 3.6116 px; 1 teleconference, σ0 = 5.4174 px).
void BM_FilterFrame(benchmark::State& state) {
  Lab& lab = TheLab();
  const int look = static_cast<int>(state.range(0));
  tracker::LocalFilterOptions o;
  o.sigma_px = tracker::LocalAppearanceSigma(look == 0 ? 2.0 : 3.0);
  const tracker::LocalFilter filter(o);
  const Eigen::Matrix3Xd points = lab.model->SynthesizePoints(Eigen::VectorXd::Zero(7));
  cv::Rect box;
  for (Eigen::Index p = 0; p < points.cols(); ++p) {
    const auto uv = tracker::Project(lab.cameras[look].P, points.col(p));
    const cv::Rect pixel(static_cast<int>(uv->x()) - 1, static_cast<int>(uv->y()) - 1, 4, 4);
    box = box.empty() ? pixel : (box | pixel);
  }
  tracker::DescriptorPlanes planes;
  for (auto _ : state) {
    filter.FilterFrame(lab.frames[look], box, &planes);
    benchmark::DoNotOptimize(planes.planes[0].data);
  }
  state.counters["roi_px"] = planes.roi.area();
  state.counters["taps"] = filter.taps().size();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FilterFrame)
    ->Arg(0)
    ->Arg(1)
    ->ArgNames({"beads0_tele1"})
    ->Unit(benchmark::kMillisecond);

/// One cost evaluation's descriptors: LA(α) (eq. 2.9) and the image's descriptors at 51
/// projected points (eq. 2.8, bilinear).
void BM_LocalEvaluation(benchmark::State& state) {
  Lab& lab = TheLab();
  tracker::LocalAppearanceModel model;
  for (int p = 0; p < 51; ++p) model.points.push_back(5 * p);
  model.la0 = Eigen::VectorXf::Zero(8 * 51);
  model.mla = Eigen::MatrixXf::Random(8 * 51, 7);
  const tracker::LocalFilter filter(tracker::LocalFilterOptions{});
  tracker::DescriptorPlanes planes;
  filter.FilterFrame(lab.frames[1], cv::Rect(0, 0, lab.frames[1].cols, lab.frames[1].rows),
                     &planes);
  std::vector<float> uv(2 * 51), image(8 * 51), synthetic(8 * 51);
  int k = 0;
  for (auto _ : state) {
    const Eigen::VectorXd alpha = Alpha(k++);
    const Eigen::Matrix3Xd points = lab.model->SynthesizePoints(alpha);
    for (int p = 0; p < 51; ++p) {
      const auto x = tracker::Project(lab.cameras[1].P, points.col(model.points[p]));
      uv[2 * p] = static_cast<float>(x->x()), uv[2 * p + 1] = static_cast<float>(x->y());
    }
    tracker::SampleDescriptors(planes, uv.data(), 51, image.data());
    model.Predict(alpha, synthetic.data());
    benchmark::DoNotOptimize(image.data());
    benchmark::DoNotOptimize(synthetic.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LocalEvaluation)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
