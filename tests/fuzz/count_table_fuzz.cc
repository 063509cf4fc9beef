// Fuzz harness: the labelled count tables (analysis::ParseCountTable in both orientations) and
// square tables (analysis::ParseSquareTable), read from memory; a table that reads has its
// measures computed and written as JSON, as `plavis analyze counts --json` does.
#include "analysis/confusion.h"
#include "analysis/json_text.h"
#include "analysis/measures.h"
#include "analysis/summary.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plavis;
  const std::string_view text = fuzz::AsText(data, size);
  fuzz::ExpectParsedOrRefused([&] {
    const analysis::ConfusionMatrix m =
        analysis::ParseCountTable(text, "fuzz.tsv", analysis::Orientation::kStimuliAsRows);
    const std::string json =
        analysis::JsonText(analysis::MeasuresToJson(analysis::ComputeMeasures(m)));
    if (json.empty()) __builtin_trap();
  });
  fuzz::ExpectParsedOrRefused([&] {
    (void)analysis::ParseCountTable(text, "fuzz.tsv", analysis::Orientation::kStimuliAsColumns);
  });
  fuzz::ExpectParsedOrRefused([&] { (void)analysis::ParseSquareTable(text, "fuzz.tsv"); });
  return 0;
}
