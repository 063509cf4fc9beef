// Fuzz harness: the analysis of a response log, on inputs shaped as those of
// tests/fuzz/response_log_fuzz.cc (tests/fuzz/log_input.h): a log that reads is summarised
// (every section of summary.json, 100 bootstrap replicates), written as summary.json's text
// and rendered as report.html, as `plavis analyze log --out` does. A log that reads must never
// crash the analysis.
#include "analysis/json_text.h"
#include "analysis/report.h"
#include "analysis/summary.h"
#include "tests/fuzz/log_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plavis;
  if (size == 0) return 0;
  const fuzz::LogInput input = fuzz::DecodeLogInput(data, size);
  fuzz::ExpectParsedOrRefused([&] {
    const analysis::LogCube cube = fuzz::ReadLog(input);
    analysis::SummaryOptions summary;
    summary.bootstrap.replicates = 100;
    if (!input.by_participant) summary.bootstrap_unit = analysis::BootstrapUnit::kTrial;
    const core::Json json = analysis::SummarizeLog(cube, fuzz::Inventory(), summary);
    if (analysis::JsonText(json).empty() || analysis::RenderReport(json).empty()) __builtin_trap();
  });
  return 0;
}
