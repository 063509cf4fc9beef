// Micro-benchmarks of the analysis layer (figures in docs/BENCHMARKS.md).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "analysis/features.h"
#include "analysis/hclust.h"
#include "analysis/measures.h"
#include "analysis/response_log.h"
#include "analysis/synthetic_log.h"

namespace plavis::analysis {
namespace {

const std::string kRoot = PLAVIS_SOURCE_DIR;

ConfusionMatrix Plf() {
  return ReadCountTable(kRoot + "/corpora/data/thesis-table5.3-plf.tsv",
                        Orientation::kStimuliAsColumns);
}

void BM_ComputeMeasures(benchmark::State& state) {
  const ConfusionMatrix m = Plf();
  for (auto _ : state) benchmark::DoNotOptimize(ComputeMeasures(m));
}
BENCHMARK(BM_ComputeMeasures);

void BM_Bootstrap2000(benchmark::State& state) {
  const ConfusionMatrix m = Plf();
  for (auto _ : state) benchmark::DoNotOptimize(Bootstrap(m, BootstrapOptions{}));
}
BENCHMARK(BM_Bootstrap2000)->Unit(benchmark::kMillisecond);

void BM_SingleLinkageThesis(benchmark::State& state) {
  const ConfusionMatrix m = Plf();
  const Eigen::MatrixXd d = Dissimilarity(Similarity(m));
  for (auto _ : state) benchmark::DoNotOptimize(Cluster(d, m.stimuli, Linkage::kSingle));
}
BENCHMARK(BM_SingleLinkageThesis);

void BM_ReadResponseLog(benchmark::State& state) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "plavis-bench-log.tsv").string();
  std::map<std::string, ConfusionMatrix> patterns;
  for (const char* c : {"nil", "natural", "plf"}) {
    patterns[c] = ReadCountTable(kRoot + "/corpora/data/thesis-table5.3-" + c + ".tsv",
                                 Orientation::kStimuliAsColumns);
  }
  SyntheticLogOptions options;
  options.participants = 200;
  std::int64_t rows = 0;
  {
    std::ofstream out(path);
    rows = WriteSyntheticLog(out, {"nil", "natural", "plf"}, patterns, options);
  }
  const FeatureTable inventory = FeatureTable::Read(kRoot + "/corpora/data/consonants-fr.tsv");
  LogOptions log_options;
  log_options.quiet = true;
  for (auto _ : state) benchmark::DoNotOptimize(ReadResponseLog(path, inventory, log_options));
  state.SetItemsProcessed(state.iterations() * rows);
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReadResponseLog)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace plavis::analysis

BENCHMARK_MAIN();
