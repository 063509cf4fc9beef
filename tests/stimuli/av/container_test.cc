// The names of the containers (stimuli/av/container.h), written out by hand.
#include "stimuli/av/container.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

// The names of the muxers, file extensions, designs and manifests, written out by hand.
TEST(Container, NamesAndParsesEveryContainer) {
  EXPECT_EQ(ContainerName(Container::kMp4), "mp4");
  EXPECT_EQ(ContainerName(Container::kWebm), "webm");
  EXPECT_EQ(ParseContainer("mp4", "containers"), Container::kMp4);
  EXPECT_EQ(ParseContainer("webm", "containers"), Container::kWebm);
  ASSERT_EQ(kContainers.size(), 2u);
  for (Container c : kContainers) EXPECT_EQ(ParseContainer(ContainerName(c), "c"), c);
}

TEST(Container, RefusesOtherNamesNamingTheField) {
  for (const std::string bad : {"avi", "", "MP4", ".mp4", "mkv"}) {
    try {
      ParseContainer(bad, "d.json: 'containers'");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const core::InputError& e) {
      EXPECT_EQ(std::string(e.what()), "d.json: 'containers': expected mp4 or webm, got " + bad);
    }
  }
}

}  // namespace
}  // namespace plavis::stimuli
