#pragma once
// Error types shared by every module (STYLE.md 5): bad input or configuration throws, and the
// message names the file, line, column or parameter and what was expected.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace plavis::core {

/// Base of every error thrown by plavis. Caught once, in `main` or in an HTTP handler.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad user input (a file, a row, a field, a parameter). The message is complete and meant to
/// be shown to the user as it is.
class InputError : public Error {
 public:
  using Error::Error;
};

/// "file:line: column 'name': " — the prefix of an input error about one field of a table.
/// `line` is 1-based; 0 omits it. An empty `column` omits the column part.
std::string Where(std::string_view file, std::int64_t line, std::string_view column = {});

/// Throws InputError("<where>what") — a shorthand used by the parsers.
[[noreturn]] void ThrowInput(std::string_view file, std::int64_t line, std::string_view column,
                             std::string_view what);

}  // namespace plavis::core
