#pragma once
// summary.json as text: indented like JSON pretty-printers, but an array of numbers, strings,
// booleans or nulls stays on one line (matrix rows, label lists, the columns of
// participant_rates), which makes the file shorter, faster to write and easier to read.

#include <string>

#include "core/json.h"

namespace plavis::analysis {

/// Objects one key per line in their order, indented by 2 spaces per level; arrays of scalars
/// on one line, other arrays one element per line; numbers in the shortest form that reads
/// back to the same value (std::to_chars), non-finite numbers as null; strings escaped as JSON
/// requires, invalid UTF-8 bytes replaced by U+FFFD. Ends without a newline.
std::string JsonText(const core::Json& value);

}  // namespace plavis::analysis
