// Fuzz harness: a stimulus set's manifest.json as `plavis experiment init` and `plavis serve`
// read it (experiment::ReadStimulusSet), for the mp4 and the webm container.
#include "experiment/design/experiment_design.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plavis;
  if (size == 0) return 0;
  const bool webm = data[0] & 1;
  fuzz::WriteScratch("manifest.json", fuzz::AsText(data + 1, size - 1));
  fuzz::ExpectParsedOrRefused([&] {
    const experiment::StimulusSet set =
        experiment::ReadStimulusSet(fuzz::ScratchDir(), webm ? "webm" : "mp4");
    (void)set.stimuli.size();
  });
  return 0;
}
