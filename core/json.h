#pragma once
// JSON through nlohmann-json (a well-kept, header-only parser: chosen over writing one).
// ordered_json keeps keys in insertion order, so outputs read in a stable, documented order.

#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

namespace plavis::core {

using Json = nlohmann::ordered_json;

/// Parses a JSON document read from `source` (a file name, for messages). Every way the text can
/// fail to be JSON — a syntax error (with its line), a number a double cannot hold — is an
/// InputError naming the source: the one JSON reader of every file a user gives.
Json ParseJson(std::string_view text, std::string_view source);

/// A number, or null when absent.
inline Json OptionalNumber(const std::optional<double>& value) {
  return value ? Json(*value) : Json(nullptr);
}

}  // namespace plavis::core
