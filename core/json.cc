#include "core/json.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace plavis::core {

Json ParseJson(std::string_view text, std::string_view source) {
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    const std::size_t end = std::min<std::size_t>(e.byte, text.size());
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(end), '\n');
    ThrowInput(source, line, {}, std::string("invalid JSON: ") + e.what());
  } catch (const Json::exception& e) {
    // out_of_range for a number no double holds (1e999), found by tests/fuzz/design_json.
    ThrowInput(source, 0, {}, std::string("invalid JSON: ") + e.what());
  }
}

const Json* FindPath(const Json& j, std::initializer_list<std::string_view> path) {
  const Json* at = &j;
  for (const std::string_view key : path) {
    if (!at->is_object()) return nullptr;
    const auto it = at->find(std::string(key));
    if (it == at->end()) return nullptr;
    at = &*it;
  }
  return at;
}

double NumberAt(const Json& j, std::initializer_list<std::string_view> path) {
  const Json* at = FindPath(j, path);
  return at != nullptr && at->is_number() ? at->get<double>() : std::nan("");
}

}  // namespace plavis::core
