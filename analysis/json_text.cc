#include "analysis/json_text.h"

#include <charconv>
#include <cmath>

namespace plavis::analysis {
namespace {

using core::Json;

/// Length of the valid UTF-8 sequence at s[i], or 0.
std::size_t Utf8Length(const std::string& s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t n = c < 0x80           ? 1
                  : (c >> 5) == 0x6  ? 2
                  : (c >> 4) == 0xE  ? 3
                  : (c >> 3) == 0x1E ? 4
                                     : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  }
  if (n == 2 && c < 0xC2) return 0;                          // overlong
  if (n == 3 && c == 0xE0 && byte(i + 1) < 0xA0) return 0;   // overlong
  if (n == 3 && c == 0xED && byte(i + 1) >= 0xA0) return 0;  // surrogate
  if (n == 4 && (c > 0xF4 || (c == 0xF0 && byte(i + 1) < 0x90))) return 0;
  if (n == 4 && c == 0xF4 && byte(i + 1) >= 0x90) return 0;  // above U+10FFFF
  return n;
}

void AppendString(const std::string& s, std::string& out) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
      ++i;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      static const char* kHex = "0123456789abcdef";
      if (c == '\n') {
        out += "\\n";
      } else if (c == '\t') {
        out += "\\t";
      } else if (c == '\r') {
        out += "\\r";
      } else {
        out += "\\u00";
        out += kHex[(c >> 4) & 0xF];
        out += kHex[c & 0xF];
      }
      ++i;
    } else {
      const std::size_t n = Utf8Length(s, i);
      if (n == 0) {
        out += "\xEF\xBF\xBD";  // U+FFFD for a byte that is not UTF-8
        ++i;
      } else {
        out.append(s, i, n);
        i += n;
      }
    }
  }
  out += '"';
}

void AppendScalar(const Json& v, std::string& out) {
  char buffer[32];
  switch (v.type()) {
    case Json::value_t::null:
      out += "null";
      return;
    case Json::value_t::boolean:
      out += v.get<bool>() ? "true" : "false";
      return;
    case Json::value_t::string:
      AppendString(v.get_ref<const std::string&>(), out);
      return;
    case Json::value_t::number_integer: {
      const auto r = std::to_chars(buffer, buffer + sizeof(buffer), v.get<std::int64_t>());
      out.append(buffer, r.ptr);
      return;
    }
    case Json::value_t::number_unsigned: {
      const auto r = std::to_chars(buffer, buffer + sizeof(buffer), v.get<std::uint64_t>());
      out.append(buffer, r.ptr);
      return;
    }
    case Json::value_t::number_float: {
      const double x = v.get<double>();
      if (!std::isfinite(x)) {
        out += "null";
        return;
      }
      const auto r = std::to_chars(buffer, buffer + sizeof(buffer), x);
      out.append(buffer, r.ptr);
      return;
    }
    default:
      out += v.dump();  // binary values: nlohmann's own form
  }
}

bool Scalar(const Json& v) { return !v.is_object() && !v.is_array(); }

void Append(const Json& v, int depth, std::string& out) {
  const auto newline = [&](int d) {
    out += '\n';
    out.append(static_cast<std::size_t>(2 * d), ' ');
  };
  if (v.is_object()) {
    if (v.empty()) {
      out += "{}";
      return;
    }
    out += '{';
    bool first = true;
    for (const auto& [key, child] : v.items()) {
      if (!first) out += ',';
      first = false;
      newline(depth + 1);
      AppendString(key, out);
      out += ": ";
      Append(child, depth + 1, out);
    }
    newline(depth);
    out += '}';
  } else if (v.is_array()) {
    if (v.empty()) {
      out += "[]";
      return;
    }
    bool scalars = true;
    for (const auto& child : v) scalars = scalars && Scalar(child);
    out += '[';
    bool first = true;
    for (const auto& child : v) {
      if (!first) out += scalars ? ", " : ",";
      first = false;
      if (!scalars) newline(depth + 1);
      Append(child, depth + 1, out);
    }
    if (!scalars) newline(depth);
    out += ']';
  } else {
    AppendScalar(v, out);
  }
}

}  // namespace

std::string JsonText(const Json& value) {
  std::string out;
  Append(value, 0, out);
  return out;
}

}  // namespace plavis::analysis
