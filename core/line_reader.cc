#include "core/line_reader.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

#include <sys/stat.h>

#include "core/error.h"

namespace plavis::core {

LineReader::LineReader(const std::string& path, std::size_t buffer_bytes) : path_(path) {
  if (path == "-") {
    file_ = stdin;
    path_ = "<stdin>";
  } else {
    file_ = std::fopen(path.c_str(), "rb");
    if (file_ == nullptr) {
      throw InputError(path + ": cannot open for reading: " + std::strerror(errno));
    }
    owns_file_ = true;
    // A small file gets a buffer of its size (it grows if the file does): zeroing a 1 MiB
    // buffer for a few lines was most of the time of reading small files (seen in the fuzz
    // harnesses of tests/fuzz).
    struct stat st {};
    if (::fstat(::fileno(file_), &st) == 0 && S_ISREG(st.st_mode))
      buffer_bytes = std::min<std::size_t>(buffer_bytes, static_cast<std::size_t>(st.st_size) + 1);
  }
  buffer_.resize(std::max<std::size_t>(buffer_bytes, 4096));
}

LineReader::~LineReader() {
  if (owns_file_ && file_ != nullptr) std::fclose(file_);
}

bool LineReader::Refill() {
  if (eof_) return false;
  // Keep the unread tail, grow the buffer if one line fills it entirely.
  const std::size_t tail = end_ - begin_;
  if (begin_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, tail);
    begin_ = 0;
    end_ = tail;
  }
  if (end_ == buffer_.size()) buffer_.resize(buffer_.size() * 2);
  const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_);
  if (got == 0) {
    if (std::ferror(file_)) throw InputError(path_ + ": read error: " + std::strerror(errno));
    eof_ = true;
    return false;
  }
  end_ += got;
  return true;
}

bool LineReader::Next(std::string_view& line) {
  std::size_t scanned = begin_;
  while (true) {
    const char* start = buffer_.data() + scanned;
    const void* nl = std::memchr(start, '\n', end_ - scanned);
    if (nl != nullptr) {
      const std::size_t pos = static_cast<const char*>(nl) - buffer_.data();
      std::size_t stop = pos;
      if (stop > begin_ && buffer_[stop - 1] == '\r') --stop;
      line = std::string_view(buffer_.data() + begin_, stop - begin_);
      begin_ = pos + 1;
      ++line_number_;
      return true;
    }
    const std::size_t consumed = scanned - begin_;
    const std::size_t unread = end_ - begin_;
    if (!Refill()) {
      if (unread == 0) return false;
      // Last line without a final newline.
      std::size_t stop = end_;
      if (stop > begin_ && buffer_[stop - 1] == '\r') --stop;
      line = std::string_view(buffer_.data() + begin_, stop - begin_);
      begin_ = end_;
      ++line_number_;
      return true;
    }
    scanned = begin_ + unread;
    (void)consumed;
  }
}

Delimiter DelimiterForPath(std::string_view path) {
  if (path.size() >= 4) {
    std::string ext(path.substr(path.size() - 4));
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".csv") return Delimiter::kComma;
  }
  return Delimiter::kTab;
}

bool FieldSplitter::Split(std::string_view line, std::vector<std::string_view>& fields,
                          std::string* error) {
  fields.clear();
  if (delimiter_ == Delimiter::kTab) {
    // Fields of a log are short: find the tabs 8 bytes at a time (SWAR: a byte equal to '\t'
    // becomes 0 after the xor; the exact per-byte zero test below sets its high bit and no
    // other) rather than with a memchr call per field.
    const char* data = line.data();
    const std::size_t n = line.size();
    std::size_t start = 0;
    std::size_t i = 0;
    constexpr std::uint64_t kTabs = 0x0909090909090909ULL;
    constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7FULL;
    for (; i + 8 <= n; i += 8) {
      std::uint64_t word;
      std::memcpy(&word, data + i, 8);
      const std::uint64_t x = word ^ kTabs;
      std::uint64_t hits = ~(((x & kLow7) + kLow7) | x | kLow7);
      while (hits != 0) {
        const std::size_t pos = i + (static_cast<std::size_t>(__builtin_ctzll(hits)) >> 3);
        fields.emplace_back(data + start, pos - start);
        start = pos + 1;
        hits &= hits - 1;
      }
    }
    for (; i < n; ++i) {
      if (data[i] == '\t') {
        fields.emplace_back(data + start, i - start);
        start = i + 1;
      }
    }
    fields.emplace_back(data + start, n - start);
    return true;
  }
  // CSV with quotes.
  unquoted_.clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  // Reserve so that views into unquoted_ stay valid while it grows.
  unquoted_.reserve(std::count(line.begin(), line.end(), '"') / 2 + 1);
  while (true) {
    if (i < n && line[i] == '"') {
      std::string value;
      ++i;
      while (true) {
        if (i >= n) {
          if (error) *error = "unterminated quoted field (quoted newlines are not supported)";
          return false;
        }
        if (line[i] == '"') {
          if (i + 1 < n && line[i + 1] == '"') {
            value += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        value += line[i++];
      }
      if (i < n && line[i] != ',') {
        if (error) *error = "text after a closing quote at character " + std::to_string(i + 1);
        return false;
      }
      unquoted_.push_back(std::move(value));
      fields.emplace_back(unquoted_.back());
    } else {
      const std::size_t comma = line.find(',', i);
      const std::size_t stop = comma == std::string_view::npos ? n : comma;
      fields.emplace_back(line.substr(i, stop - i));
      i = stop;
    }
    if (i >= n) return true;
    ++i;  // skip the comma
    if (i == n) {
      fields.emplace_back();
      return true;
    }
  }
}

}  // namespace plavis::core
