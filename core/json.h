#pragma once
// JSON through nlohmann-json (a well-kept, header-only parser: chosen over writing one).
// ordered_json keeps keys in insertion order, so outputs read in a stable, documented order.

#include <nlohmann/json.hpp>
#include <optional>

namespace plavis::core {

using Json = nlohmann::ordered_json;

/// A number, or null when absent.
inline Json OptionalNumber(const std::optional<double>& value) {
  return value ? Json(*value) : Json(nullptr);
}

}  // namespace plavis::core
