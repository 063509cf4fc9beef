#pragma once
// A small tab-separated table with a required header, read whole (a session's files and the
// appearance folders' are a few thousand rows at most), whose errors name the file, line and
// column: the one TSV reader of tracker/build's session reader and of tracker/appearance.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace plavis::tracker {

class TsvTable {
 public:
  /// Reads `path`: blank lines and lines starting with '#' are skipped, the first other line
  /// is the header, which must hold every `required` column. Throws InputError naming the
  /// file (and line) when it cannot be read, is empty, misses a column or has a row with
  /// another number of fields than the header.
  TsvTable(const std::filesystem::path& path, const std::vector<std::string>& required);

  std::size_t size() const { return rows_.size(); }
  const std::vector<std::string>& header() const { return header_; }
  /// Index of a column, or -1.
  int Column(const std::string& name) const;
  const std::string& At(std::size_t row, const std::string& column) const;
  const std::string& At(std::size_t row, int column) const { return rows_[row][column]; }
  /// A finite number / an integer; throws InputError naming file, line and column otherwise.
  double Number(std::size_t row, const std::string& column) const;
  long long Integer(std::size_t row, const std::string& column) const;
  /// Throws InputError("<file>:<line>: column '<column>': <what>").
  [[noreturn]] void Fail(std::size_t row, const std::string& column, const std::string& what) const;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::int64_t> lines_;
};

}  // namespace plavis::tracker
