// Fuzz harness: the JSON a lab writes by hand — the experiment design (experiment.json,
// experiment::ParseExperimentDesign) and the stimulus design (stimuli::ParseDesign), from the
// same bytes, parsed by core::ParseJson as ReadExperimentDesign and ReadDesign do (in memory:
// those two only add core::ReadFile).
#include "experiment/design/experiment_design.h"
#include "stimuli/set/set_design.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plavis;
  static const std::vector<std::string> kPhonemes = {"a", "i", "u", "y", "e", "o", "b", "d",
                                                     "g", "v", "z", "Z", "R", "l", "m", "n",
                                                     "p", "t", "k", "f", "s", "S"};
  const std::string_view text = fuzz::AsText(data, size);
  core::Json json;
  try {
    json = core::ParseJson(text, "design.json");
  } catch (const core::InputError&) {
    return 0;
  }
  fuzz::ExpectParsedOrRefused([&] {
    const experiment::ExperimentDesign design =
        experiment::ParseExperimentDesign(json, "design.json");
    // Written back with every default filled in, and read again: the same design.
    const core::Json again = experiment::ExperimentDesignToJson(design);
    if (experiment::ExperimentDesignToJson(experiment::ParseExperimentDesign(again, "again")) !=
        again)
      __builtin_trap();
  });
  fuzz::ExpectParsedOrRefused([&] {
    const stimuli::StimulusDesign design = stimuli::ParseDesign(json, "design.json", kPhonemes);
    (void)design.NeededTokens();
  });
  return 0;
}
