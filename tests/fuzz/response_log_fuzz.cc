// Fuzz harness: the response-log reader (analysis::ReadResponseLog), TSV and CSV, with the
// French consonant inventory, with participant/session keys or not and every trial selection.
// (tests/fuzz/log_summary_fuzz.cc goes on to the analysis of the logs that read.)
#include "analysis/features.h"
#include "analysis/response_log.h"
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
    if (cube.stats.trials > cube.stats.rows) __builtin_trap();
  });
  return 0;
}
