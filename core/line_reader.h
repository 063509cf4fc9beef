#pragma once
// Streaming line and field reading for large delimited files: memory stays bounded by the
// buffer and the longest line, whatever the number of rows.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace plavis::core {

/// Reads a text file line by line through a fixed-size buffer. Lines are returned without
/// their end-of-line ("\n" or "\r\n"). "-" reads standard input. Throws InputError when the
/// file cannot be opened.
class LineReader {
 public:
  explicit LineReader(const std::string& path, std::size_t buffer_bytes = 1 << 20);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// Next line into `line` (valid until the next call); false at end of file.
  bool Next(std::string_view& line);
  /// 1-based number of the line last returned.
  std::int64_t line_number() const { return line_number_; }
  const std::string& path() const { return path_; }

 private:
  bool Refill();

  std::string path_;
  std::FILE* file_ = nullptr;
  bool owns_file_ = false;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;  // first unread byte
  std::size_t end_ = 0;    // one past the last valid byte
  bool eof_ = false;
  std::int64_t line_number_ = 0;
};

/// Field separator of a delimited file.
enum class Delimiter { kTab, kComma };

/// Tab for .tsv/.txt/.tab, comma for .csv (case-insensitive); tab otherwise.
Delimiter DelimiterForPath(std::string_view path);

/// Splits one line into fields. TSV: no quoting (a tab always separates). CSV: RFC 4180 quoting
/// ("a,b" and "" for a quote) within the line. The views stay valid until the next call.
class FieldSplitter {
 public:
  explicit FieldSplitter(Delimiter delimiter) : delimiter_(delimiter) {}
  /// Fills `fields`; returns false (with `error` set) on malformed quoting.
  bool Split(std::string_view line, std::vector<std::string_view>& fields, std::string* error);

 private:
  Delimiter delimiter_;
  std::vector<std::string> unquoted_;
};

}  // namespace plavis::core
