#include "stimuli/av/container.h"

#include <string>

#include "core/error.h"

namespace plavis::stimuli {

std::string_view ContainerName(Container container) {
  switch (container) {
    case Container::kMp4:
      return "mp4";
    case Container::kWebm:
      return "webm";
  }
  throw core::Error("ContainerName: not a container (" +
                    std::to_string(static_cast<int>(container)) + ")");
}

Container ParseContainer(std::string_view name, std::string_view what) {
  for (Container container : kContainers)
    if (name == ContainerName(container)) return container;
  throw core::InputError(std::string(what) + ": expected mp4 or webm, got " + std::string(name));
}

}  // namespace plavis::stimuli
