#pragma once
// The fields of the JSON files a user writes (experiment.json, stimulus-set designs): one set of
// checks, so that every message has the same shape — "<file>: '<field path>': <what was
// expected>, got <what was there>" — and names the file and the field.

#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/json.h"

namespace plavis::core {

/// "<source>: '<path>'": where a field is, the prefix of FieldError's messages (for a parser
/// of one value that takes the name of what it parses, e.g. stimuli::ParseContainer).
std::string FieldLocation(std::string_view source, std::string_view path);

/// Throws InputError(FieldLocation(source, path) + ": <what>").
[[noreturn]] void FieldError(std::string_view source, std::string_view path, std::string_view what);

/// What a value is, for "got ...": its JSON type ("string", "array", ...), or its text for a
/// number ("2.5").
std::string DescribeValue(const Json& value);

/// A string (non-empty unless `allow_empty`).
std::string StringField(const Json& value, std::string_view source, std::string_view path,
                        bool allow_empty = false);
/// A number (integer or not).
double NumberField(const Json& value, std::string_view source, std::string_view path);
/// An integer in [lo, hi].
long long IntegerField(const Json& value, std::string_view source, std::string_view path,
                       long long lo, long long hi);
/// An array of strings (each may be empty).
std::vector<std::string> StringListField(const Json& value, std::string_view source,
                                         std::string_view path);
/// An array of numbers.
std::vector<double> NumberListField(const Json& value, std::string_view source,
                                    std::string_view path);
/// true or false.
bool BooleanField(const Json& value, std::string_view source, std::string_view path);

/// Refuses a key of `object` that is not in `known`, naming it and listing the known keys
/// ("<path>.<key>': unknown key (known: a, b, c)"; `path` empty at the top level).
void CheckKnownKeys(const Json& object, const std::set<std::string>& known, std::string_view source,
                    std::string_view path);

}  // namespace plavis::core
