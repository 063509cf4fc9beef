#pragma once
// The context a caller adds to an options struct's error (docs/ARCHITECTURE.md "Error policy").

#include <string>
#include <string_view>

#include "core/error.h"

namespace plavis::core {

/// Runs `check` (an options struct's `Check`) and rethrows the InputError it throws with
/// `context` before its message: for a caller that names where the options come from (a file,
/// a camera, a command), e.g. WithContext("speaker synth: ", [&] { options.Check(); }).
template <typename Check>
void WithContext(std::string_view context, const Check& check) {
  try {
    check();
  } catch (const InputError& e) {
    throw InputError(std::string(context) + e.what());
  }
}

}  // namespace plavis::core
