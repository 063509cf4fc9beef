// Fuzz harness: the analysis of a response log, on inputs shaped as those of
// tests/fuzz/response_log_fuzz.cc (the first byte chooses the options): a log that reads is
// summarised (every section of summary.json, 100 bootstrap replicates), written as
// summary.json's text and rendered as report.html, as `plavis analyze log --out` does. A log
// that reads must never crash the analysis.
#include "analysis/features.h"
#include "analysis/json_text.h"
#include "analysis/report.h"
#include "analysis/response_log.h"
#include "analysis/summary.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plavis;
  static const analysis::FeatureTable inventory =
      analysis::FeatureTable::Read(PLAVIS_FUZZ_CONSONANTS_TSV);
  if (size == 0) return 0;
  // The first byte chooses the format and the options, the rest is the file.
  const std::uint8_t mode = data[0];
  const std::string name = (mode & 1) ? "log.csv" : "log.tsv";
  const auto path = fuzz::WriteScratch(name, fuzz::AsText(data + 1, size - 1));
  analysis::LogOptions options;
  options.quiet = true;
  if (mode & 2) options.extra_keys = {"participant", "session"};
  if (mode & 4) options.selection.include_incongruent = true;
  if (mode & 16) options.selection.include_practice = true;
  if (mode & 8) options.selection.stimulus = analysis::StimulusSide::kVideo;
  fuzz::ExpectParsedOrRefused([&] {
    const analysis::LogCube cube = analysis::ReadResponseLog(path.string(), inventory, options);
    analysis::SummaryOptions summary;
    summary.bootstrap.replicates = 100;
    if (!(mode & 2)) summary.bootstrap_unit = analysis::BootstrapUnit::kTrial;
    const plavis::core::Json json = analysis::SummarizeLog(cube, inventory, summary);
    if (analysis::JsonText(json).empty() || analysis::RenderReport(json).empty()) __builtin_trap();
  });
  return 0;
}
