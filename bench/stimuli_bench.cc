// Frames per second of the stimuli's renderers (one thread, 384 × 576) and encoders: the
// figures of docs/BENCHMARKS.md, "Stimuli". items_per_second = frames per second (wall clock:
// llvmpipe rasterises on threads of its own).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "corpora/speaker/recording_session.h"
#include "corpora/speaker/speaker_video.h"
#include "corpora/speaker/virtual_speaker.h"
#include "stimuli/av/video_encoder.h"
#include "stimuli/set/model_video.h"
#include "tracker/build/model_builder.h"
#include "tracker/model/face_mesh.h"

namespace {

using namespace plavis;

/// The default model of the virtual speaker, built once (speaker synth + model build).
struct Lab {
  speaker::VirtualSpeaker person;
  std::unique_ptr<tracker::ShapeModel> model;
  tracker::FaceMesh mesh;
  Lab() {
    const auto dir = std::filesystem::temp_directory_path() / "plavis-bench-session";
    std::filesystem::remove_all(dir);
    speaker::StudioOptions studio;
    studio.tracking = false;  // the stimuli need the four views only
    speaker::RecordSession(person, studio, dir, true);
    tracker::BuildOptions options;
    options.quiet = true;
    model = std::make_unique<tracker::ShapeModel>(
        tracker::BuildModel(tracker::ReadSession(dir), options).pca.model);
    mesh = tracker::BuildFaceMesh(*model);
    std::filesystem::remove_all(dir);
  }
};
Lab& TheLab() {
  static Lab lab;
  return lab;
}

/// A jaw and lip movement: α_jaw1 = 2 sin, α_lips1 = 1.5 cos over 50 frames.
Eigen::VectorXd Alpha(int k) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
  a[0] = 2 * std::sin(2 * M_PI * k / 50);
  a[1] = 1.5 * std::cos(2 * M_PI * k / 50);
  return a;
}

void BM_ModelFrame(benchmark::State& state) {
  Lab& lab = TheLab();
  stimuli::ModelVideoOptions options;
  options.style = static_cast<stimuli::ModelStyle>(state.range(0));
  stimuli::ModelFrameRenderer renderer(*lab.model, lab.mesh, options);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Frame(Alpha(k++), {}));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModelFrame)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->ArgNames({"plf0_gouraud1_textured2"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_NaturalFrame(benchmark::State& state) {
  Lab& lab = TheLab();
  speaker::NaturalOptions options;
  options.look = state.range(0) == 0 ? speaker::NaturalOptions::Look::kBeads
                                     : speaker::NaturalOptions::Look::kTeleconference;
  options.supersample = static_cast<int>(state.range(1));
  speaker::NaturalFilm film(lab.person, options);
  std::vector<speaker::Posture> postures;
  for (const char* v : {"rest", "a", "u", "ibi", "afa"})
    postures.push_back(lab.person.Articulate(speaker::TargetOf(v), 7));
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(film.Frame(postures[k % postures.size()], k));
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NaturalFrame)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 2})
    ->ArgNames({"beads0_tele1", "supersample"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_Encode(benchmark::State& state) {
  Lab& lab = TheLab();
  stimuli::ModelVideoOptions options;
  stimuli::ModelFrameRenderer renderer(*lab.model, lab.mesh, options);
  std::vector<core::Image> frames;
  for (int k = 0; k < 50; ++k) frames.push_back(renderer.Frame(Alpha(k), {}));
  const auto container = state.range(0) == 0 ? stimuli::Container::kMp4 : stimuli::Container::kWebm;
  for (auto _ : state) {
    stimuli::VideoEncoder encoder(container, 384, 576, {50, 1});
    for (const auto& f : frames) encoder.Add(f);
    benchmark::DoNotOptimize(encoder.Finish());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames.size()));
}
BENCHMARK(BM_Encode)->Arg(0)->Arg(1)->ArgNames({"h264_0_vp9_1"})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
