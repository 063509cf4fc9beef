#pragma once
// JSON through nlohmann-json (a well-kept, header-only parser: chosen over writing one).
// ordered_json keeps keys in insertion order, so outputs read in a stable, documented order.

#include <initializer_list>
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

/// The value at `path` (object keys, outermost first) in `j`, or nullptr when a key is missing
/// or a step is not an object. What reading a document that may lack a key needs: nlohmann's
/// const operator[] on a missing key is undefined behaviour (it reads past the object's end).
const Json* FindPath(const Json& j, std::initializer_list<std::string_view> path);

/// The number at `path`, NaN when it is missing or not a number.
double NumberAt(const Json& j, std::initializer_list<std::string_view> path);

}  // namespace plavis::core
