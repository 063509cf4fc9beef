#include "core/error.h"

namespace plavis::core {

std::string Where(std::string_view file, std::int64_t line, std::string_view column) {
  std::string out;
  out.reserve(file.size() + column.size() + 32);
  out.append(file);
  if (line > 0) out.append(":").append(std::to_string(line));
  out.append(": ");
  if (!column.empty()) out.append("column '").append(column).append("': ");
  return out;
}

void ThrowInput(std::string_view file, std::int64_t line, std::string_view column,
                std::string_view what) {
  throw InputError(Where(file, line, column) + std::string(what));
}

}  // namespace plavis::core
