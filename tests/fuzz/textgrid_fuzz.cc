// Fuzz harness: Praat TextGrids, long and short text formats (corpora::ParseTextGrid). A
// TextGrid that reads has its tiers written as JSON, as the evaluation's report does with the
// labels (nlohmann's dump refuses text that is not UTF-8).
#include "core/json.h"
#include "corpora/labels/textgrid.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plavis;
  fuzz::ExpectParsedOrRefused([&] {
    const corpora::TextGrid grid =
        corpora::ParseTextGrid(fuzz::AsText(data, size), "fuzz.TextGrid");
    core::Json tiers = core::Json::array();
    for (const corpora::Tier& tier : grid.tiers) {
      core::Json labels = core::Json::array();
      for (const corpora::Interval& interval : tier.intervals)
        labels.push_back({interval.xmin, interval.xmax, interval.text});
      tiers.push_back({{"name", tier.name}, {"labels", labels}});
    }
    if (tiers.dump().empty()) __builtin_trap();
  });
  return 0;
}
