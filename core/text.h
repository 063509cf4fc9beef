#pragma once
// Small text utilities: number parsing with clear errors, formatting, splitting.

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace plavis::core {

/// printf-style formatting into a std::string (g++ 12 has no std::format).
std::string Format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/// ISO 8601 in UTC with milliseconds, "2026-12-22T03:41:07.123Z": the time stamps of the
/// experiment store and of the simulated participants' answers.
std::string Iso8601Utc(std::chrono::system_clock::time_point t);

/// Parses a whole field as a double (decimal point '.', optional sign, exponent; "inf"/"nan"
/// refused). Returns nullopt when the field is not entirely a finite number.
std::optional<double> ParseDouble(std::string_view field);

/// Parses a whole field as a signed 64-bit integer. nullopt when not entirely an integer.
std::optional<long long> ParseInt(std::string_view field);

/// Splits `text` at every `sep` (no quoting), keeping empty fields.
std::vector<std::string_view> Split(std::string_view text, char sep);

/// Trims ASCII blanks (space, tab, CR, LF) at both ends.
std::string_view Trim(std::string_view text);

/// Whether `text` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing
/// above U+10FFFF). Text read from users' files goes into JSON, which must be UTF-8.
bool IsValidUtf8(std::string_view text);

/// Shortest round-trip decimal representation of a double ("%.17g" trimmed); used for TSV and
/// JSON numbers that scripts read back.
std::string FormatNumber(double value);

}  // namespace plavis::core
