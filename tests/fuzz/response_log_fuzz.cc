// Fuzz harness: the response-log reader (analysis::ReadResponseLog), TSV and CSV, with the
// French consonant inventory, with participant/session keys or not and every trial selection
// (tests/fuzz/log_input.h). (tests/fuzz/log_summary_fuzz.cc goes on to the analysis of the
// logs that read.)
#include "tests/fuzz/log_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plavis;
  if (size == 0) return 0;
  const fuzz::LogInput input = fuzz::DecodeLogInput(data, size);
  fuzz::ExpectParsedOrRefused([&] {
    const analysis::LogCube cube = fuzz::ReadLog(input);
    if (cube.stats.trials > cube.stats.rows) __builtin_trap();
  });
  return 0;
}
