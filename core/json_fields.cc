#include "core/json_fields.h"

#include <cstdint>

#include "core/error.h"

namespace plavis::core {

std::string FieldLocation(std::string_view source, std::string_view path) {
  return std::string(source) + ": '" + std::string(path) + "'";
}

void FieldError(std::string_view source, std::string_view path, std::string_view what) {
  throw InputError(FieldLocation(source, path) + ": " + std::string(what));
}

std::string DescribeValue(const Json& value) {
  return value.is_number() ? value.dump() : std::string(value.type_name());
}

std::string StringField(const Json& value, std::string_view source, std::string_view path,
                        bool allow_empty) {
  if (!value.is_string())
    FieldError(source, path, "expected a string, got " + std::string(value.type_name()));
  std::string text = value.get<std::string>();
  if (text.empty() && !allow_empty) FieldError(source, path, "expected a non-empty string");
  return text;
}

double NumberField(const Json& value, std::string_view source, std::string_view path) {
  if (!value.is_number())
    FieldError(source, path, "expected a number, got " + DescribeValue(value));
  return value.get<double>();
}

long long IntegerField(const Json& value, std::string_view source, std::string_view path,
                       long long lo, long long hi) {
  const std::string range = "an integer in " + std::to_string(lo) + " … " + std::to_string(hi);
  if (!value.is_number_integer() && !value.is_number_unsigned())
    FieldError(source, path, "expected an integer, got " + DescribeValue(value));
  if (value.is_number_unsigned() && value.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
    FieldError(source, path, "expected " + range);
  const long long x = value.get<long long>();
  if (x < lo || x > hi)
    FieldError(source, path, "expected " + range + ", got " + std::to_string(x));
  return x;
}

std::vector<std::string> StringListField(const Json& value, std::string_view source,
                                         std::string_view path) {
  if (!value.is_array())
    FieldError(source, path, "expected an array of strings, got " + DescribeValue(value));
  std::vector<std::string> out;
  for (const Json& entry : value) {
    if (!entry.is_string())
      FieldError(source, path, "expected an array of strings, got " + entry.dump() + " in it");
    out.push_back(entry.get<std::string>());
  }
  return out;
}

std::vector<double> NumberListField(const Json& value, std::string_view source,
                                    std::string_view path) {
  if (!value.is_array())
    FieldError(source, path, "expected an array of numbers, got " + DescribeValue(value));
  std::vector<double> out;
  for (const Json& entry : value) {
    if (!entry.is_number())
      FieldError(source, path, "expected an array of numbers, got " + entry.dump() + " in it");
    out.push_back(entry.get<double>());
  }
  return out;
}

bool BooleanField(const Json& value, std::string_view source, std::string_view path) {
  if (!value.is_boolean())
    FieldError(source, path, "expected true or false, got " + DescribeValue(value));
  return value.get<bool>();
}

void CheckKnownKeys(const Json& object, const std::set<std::string>& known, std::string_view source,
                    std::string_view path) {
  for (const auto& [key, value] : object.items()) {
    if (known.count(key)) continue;
    std::string list;
    for (const std::string& name : known) list += (list.empty() ? "" : ", ") + name;
    FieldError(source, path.empty() ? key : std::string(path) + "." + key,
               "unknown key (known: " + list + ")");
  }
}

}  // namespace plavis::core
