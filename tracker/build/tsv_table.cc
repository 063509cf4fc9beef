#include "tracker/build/tsv_table.h"

#include <algorithm>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::tracker {

TsvTable::TsvTable(const std::filesystem::path& path, const std::vector<std::string>& required)
    : name_(path.string()) {
  const std::string text = core::ReadFile(path);
  std::int64_t line_number = 0;
  for (std::string_view line : core::Split(text, '\n')) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (core::Trim(line).empty() || line.front() == '#') continue;
    const auto fields = core::Split(line, '\t');
    if (header_.empty()) {
      for (const auto f : fields) header_.emplace_back(core::Trim(f));
      for (const auto& r : required) {
        if (Column(r) < 0) core::ThrowInput(name_, line_number, {}, "missing column '" + r + "'");
      }
      continue;
    }
    if (fields.size() != header_.size()) {
      core::ThrowInput(name_, line_number, {},
                       "expected " + std::to_string(header_.size()) +
                           " tab-separated fields, got " + std::to_string(fields.size()));
    }
    rows_.emplace_back();
    for (const auto f : fields) rows_.back().emplace_back(core::Trim(f));
    lines_.push_back(line_number);
  }
  if (header_.empty()) core::ThrowInput(name_, 0, {}, "empty file (expected a header)");
}

int TsvTable::Column(const std::string& name) const {
  const auto it = std::find(header_.begin(), header_.end(), name);
  return it == header_.end() ? -1 : static_cast<int>(it - header_.begin());
}

const std::string& TsvTable::At(std::size_t row, const std::string& column) const {
  const int c = Column(column);
  if (c < 0) core::ThrowInput(name_, 0, {}, "missing column '" + column + "'");
  return rows_[row][c];
}

double TsvTable::Number(std::size_t row, const std::string& column) const {
  const auto v = core::ParseDouble(At(row, column));
  if (!v) Fail(row, column, "expected a finite number, got '" + At(row, column) + "'");
  return *v;
}

long long TsvTable::Integer(std::size_t row, const std::string& column) const {
  const auto v = core::ParseInt(At(row, column));
  if (!v) Fail(row, column, "expected an integer, got '" + At(row, column) + "'");
  return *v;
}

void TsvTable::Fail(std::size_t row, const std::string& column, const std::string& what) const {
  core::ThrowInput(name_, lines_[row], column, what);
}

}  // namespace plavis::tracker
