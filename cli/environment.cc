// The environment variables of the suite, read by the command and passed down (the libraries
// read no environment).
#include <cstdlib>

#include "cli/command.h"
#include "stimuli/gl/gl_context.h"

namespace plavis::cli {

void ApplyEnvironment() {
  const char* gl = std::getenv("PLAVIS_GL");
  stimuli::SetPreferredGlBackend(
      stimuli::ParseGlBackend(gl != nullptr ? gl : "", "environment variable PLAVIS_GL"));
}

}  // namespace plavis::cli
