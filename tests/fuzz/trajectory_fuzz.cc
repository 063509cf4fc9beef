// Fuzz harness: trajectory TSVs (tracker::ReadTrajectory), with and without the expected
// parameter columns of the shape model (jaw1 lips1 lips2 lips3 jaw2 lar1 jaw3).
#include "tests/fuzz/fuzz_input.h"
#include "tracker/model/trajectory.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plavis;
  if (size == 0) return 0;
  const bool expect_parameters = data[0] & 1;
  const auto path = fuzz::WriteScratch("trajectory.tsv", fuzz::AsText(data + 1, size - 1));
  static const std::vector<std::string> kParameters = {"jaw1", "lips1", "lips2", "lips3",
                                                       "jaw2", "lar1",  "jaw3"};
  fuzz::ExpectParsedOrRefused([&] {
    const tracker::Trajectory trajectory =
        tracker::ReadTrajectory(path, expect_parameters ? kParameters : std::vector<std::string>{});
    (void)trajectory.FrameRate();
  });
  return 0;
}
