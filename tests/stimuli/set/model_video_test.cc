// The container of a rendered trajectory's file (stimuli/set/model_video.h, ContainerOfPath).
#include "stimuli/set/model_video.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

TEST(ContainerOfPath, ByTheExtension) {
  EXPECT_EQ(ContainerOfPath("out/plf.mp4"), Container::kMp4);
  EXPECT_EQ(ContainerOfPath("plf.webm"), Container::kWebm);
  EXPECT_EQ(ContainerOfPath("a.webm.mp4"), Container::kMp4);
  for (const std::string bad : {"plf.avi", "plf", "plf.MP4", "mp4", "plf.mp4.tmp"}) {
    try {
      ContainerOfPath(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const core::InputError& e) {
      EXPECT_EQ(std::string(e.what()), bad + ": expected a .mp4 or .webm file name");
    }
  }
}

}  // namespace
}  // namespace plavis::stimuli
