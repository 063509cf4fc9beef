#include "corpora/labels/textgrid.h"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::corpora {
namespace {

// Tolerance on the contiguity of intervals: Praat writes times with 17 significant digits, so
// neighbours agree to far better than a nanosecond.
constexpr double kTimeTolerance = 1e-9;

enum class TokenKind { kString, kNumber, kFlag, kEnd };

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string text;  // string contents (unescaped), the number's spelling, or the flag
  double number = 0;
  std::int64_t line = 0;
};

// The token reader of both text formats: strings ("..." with "" for a quote), numbers, flags
// (<exists>) in order; everything else (labels such as `xmin =`, `item [2]:`, comments after
// '!') is skipped, which is how Praat reads its own text files.
class Tokenizer {
 public:
  Tokenizer(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  Token Next() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == '"') {
        return ReadString();
      } else if (c == '<') {
        return ReadFlag();
      } else if (c == '[') {
        SkipBracket();
      } else if (c == '!') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.') {
        return ReadNumber();
      } else if (IsWordChar(c)) {
        while (pos_ < text_.size() && (IsWordChar(text_[pos_]) || IsDigit(text_[pos_]))) ++pos_;
      } else {
        ++pos_;
      }
    }
    return Token{TokenKind::kEnd, "", 0, line_};
  }

  std::int64_t line() const { return line_; }

 private:
  static bool IsDigit(char c) { return c >= '0' && c <= '9'; }
  static bool IsWordChar(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
           static_cast<unsigned char>(c) >= 0x80;
  }

  Token ReadString() {
    Token token{TokenKind::kString, "", 0, line_};
    ++pos_;
    while (true) {
      if (pos_ >= text_.size()) {
        core::ThrowInput(source_, token.line, "", "unterminated string (a '\"' is missing)");
      }
      const char c = text_[pos_++];
      if (c == '"') {
        if (pos_ < text_.size() && text_[pos_] == '"') {
          token.text.push_back('"');
          ++pos_;
        } else {
          // Labels go into JSON reports: UTF-8 or a clear error (found by tests/fuzz/textgrid).
          if (!core::IsValidUtf8(token.text)) {
            core::ThrowInput(source_, token.line, "",
                             "a string that is not UTF-8 text (save the TextGrid as UTF-8 or "
                             "UTF-16)");
          }
          return token;
        }
      } else {
        if (c == '\n') ++line_;
        token.text.push_back(c);
      }
    }
  }

  Token ReadFlag() {
    Token token{TokenKind::kFlag, "", 0, line_};
    const std::size_t end = text_.find('>', pos_);
    if (end == std::string_view::npos ||
        text_.substr(pos_, end - pos_).find('\n') != std::string_view::npos) {
      core::ThrowInput(source_, line_, "", "unterminated flag (expected '<exists>')");
    }
    token.text = std::string(text_.substr(pos_, end + 1 - pos_));
    pos_ = end + 1;
    return token;
  }

  void SkipBracket() {
    const std::size_t end = text_.find(']', pos_);
    if (end == std::string_view::npos) {
      core::ThrowInput(source_, line_, "", "unterminated '[' (expected an index such as [1])");
    }
    for (std::size_t i = pos_; i < end; ++i) {
      if (text_[i] == '\n') ++line_;
    }
    pos_ = end + 1;
  }

  Token ReadNumber() {
    Token token{TokenKind::kNumber, "", 0, line_};
    const std::size_t start = pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (IsDigit(c) || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E') {
        ++pos_;
      } else {
        break;
      }
    }
    token.text = std::string(text_.substr(start, pos_ - start));
    const std::optional<double> value = core::ParseDouble(token.text);
    if (!value) {
      core::ThrowInput(source_, line_, "", "'" + token.text + "' is not a number");
    }
    token.number = *value;
    return token;
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  std::int64_t line_ = 1;
};

class Parser {
 public:
  Parser(std::string_view text, std::string_view source) : tokens_(text, source), source_(source) {}

  TextGrid Parse() {
    ExpectString("ooTextFile", "the file type");
    ExpectString("TextGrid", "the object class");
    TextGrid grid;
    grid.xmin = Number("the TextGrid's xmin");
    grid.xmax = Number("the TextGrid's xmax");
    CheckDomain(grid.xmin, grid.xmax, "the TextGrid");
    const Token exists = Next();
    if (exists.kind != TokenKind::kFlag) Fail(exists, "expected <exists> or <absent>");
    if (exists.text == "<absent>") return grid;
    if (exists.text != "<exists>") Fail(exists, "expected <exists> or <absent>");
    const long long size = Count("the number of tiers");
    for (long long i = 0; i < size; ++i) grid.tiers.push_back(ParseTier(grid));
    const Token end = Next();
    if (end.kind != TokenKind::kEnd) {
      Fail(end, "unexpected content after the last of the " + std::to_string(size) + " tiers");
    }
    return grid;
  }

 private:
  Token Next() { return tokens_.Next(); }

  [[noreturn]] void Fail(const Token& token, const std::string& what) {
    const std::string found = token.kind == TokenKind::kEnd      ? "the end of the file"
                              : token.kind == TokenKind::kString ? "\"" + token.text + "\""
                                                                 : "'" + token.text + "'";
    core::ThrowInput(source_, token.line, "", what + ", found " + found);
  }

  void ExpectString(std::string_view expected, std::string_view what) {
    const Token token = Next();
    if (token.kind != TokenKind::kString || token.text != expected) {
      Fail(token, "expected \"" + std::string(expected) + "\" (" + std::string(what) + ")");
    }
  }

  std::string String(std::string_view what) {
    const Token token = Next();
    if (token.kind != TokenKind::kString)
      Fail(token, "expected a string (" + std::string(what) + ")");
    last_line_ = token.line;
    return token.text;
  }

  double Number(std::string_view what) {
    const Token token = Next();
    if (token.kind != TokenKind::kNumber)
      Fail(token, "expected a number (" + std::string(what) + ")");
    last_line_ = token.line;
    return token.number;
  }

  long long Count(std::string_view what) {
    const Token token = Next();
    // A count above 2^31 cannot be followed by that many items in a text file one reads
    // (and would not fit the integer it is read into: found by tests/fuzz/textgrid).
    if (token.kind != TokenKind::kNumber || token.number < 0 ||
        token.number != std::floor(token.number) || token.number > 2147483647.0) {
      Fail(token,
           "expected a count, a whole number from 0 to 2147483647 (" + std::string(what) + ")");
    }
    return static_cast<long long>(token.number);
  }

  void CheckDomain(double xmin, double xmax, const std::string& what) {
    if (!(xmax >= xmin)) {
      core::ThrowInput(source_, last_line_, "",
                       what + ": xmax " + core::FormatNumber(xmax) + " is before xmin " +
                           core::FormatNumber(xmin));
    }
  }

  Tier ParseTier(const TextGrid& grid) {
    Tier tier;
    const Token klass = Next();
    if (klass.kind != TokenKind::kString ||
        (klass.text != "IntervalTier" && klass.text != "TextTier")) {
      Fail(klass, "expected a tier class \"IntervalTier\" or \"TextTier\"");
    }
    tier.is_interval = klass.text == "IntervalTier";
    tier.name = String("the tier's name");
    const std::string what = "tier '" + tier.name + "'";
    tier.xmin = Number("the xmin of " + what);
    tier.xmax = Number("the xmax of " + what);
    CheckDomain(tier.xmin, tier.xmax, what);
    const long long size = Count("the number of intervals or points of " + what);
    double previous = tier.xmin;
    for (long long i = 0; i < size; ++i) {
      Interval interval;
      const std::string item =
          what + ", " + (tier.is_interval ? "interval " : "point ") + std::to_string(i + 1);
      if (tier.is_interval) {
        interval.xmin = Number("the xmin of " + item);
        const std::int64_t xmin_line = last_line_;
        interval.xmax = Number("the xmax of " + item);
        CheckDomain(interval.xmin, interval.xmax, item);
        if (std::abs(interval.xmin - previous) > kTimeTolerance) {
          core::ThrowInput(source_, xmin_line, "",
                           item + " starts at " + core::FormatNumber(interval.xmin) +
                               " but the previous one ends at " + core::FormatNumber(previous) +
                               " (intervals must follow one another)");
        }
        previous = interval.xmax;
      } else {
        interval.xmin = interval.xmax = Number("the time of " + item);
        if (interval.xmin < previous - kTimeTolerance) {
          core::ThrowInput(source_, last_line_, "",
                           item + " at " + core::FormatNumber(interval.xmin) +
                               " is out of time order or outside the tier");
        }
        previous = interval.xmin;
      }
      interval.text = String("the label of " + item);
      tier.intervals.push_back(std::move(interval));
    }
    if (tier.is_interval && size > 0 && std::abs(previous - tier.xmax) > kTimeTolerance) {
      core::ThrowInput(source_, last_line_, "",
                       what + ": the last interval ends at " + core::FormatNumber(previous) +
                           ", not at the tier's xmax " + core::FormatNumber(tier.xmax));
    }
    return tier;
  }

  Tokenizer tokens_;
  std::string_view source_;
  std::int64_t last_line_ = 0;
};

void AppendUtf8(std::uint32_t code, std::string& out) {
  if (code < 0x80) {
    out.push_back(static_cast<char>(code));
  } else if (code < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (code >> 6)));
    out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
  } else if (code < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (code >> 12)));
    out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (code >> 18)));
    out.push_back(static_cast<char>(0x80 | ((code >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
  }
}

std::string Quote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    out.push_back(c);
    if (c == '"') out.push_back('"');
  }
  out.push_back('"');
  return out;
}

}  // namespace

const Tier* TextGrid::Find(std::string_view name) const {
  for (const Tier& tier : tiers) {
    if (tier.name == name) return &tier;
  }
  return nullptr;
}

std::string DecodeTextGridBytes(std::string_view bytes, std::string_view source) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(bytes[i]); };
  if (bytes.size() >= 3 && byte(0) == 0xEF && byte(1) == 0xBB && byte(2) == 0xBF) {
    return std::string(bytes.substr(3));
  }
  const bool le = bytes.size() >= 2 && byte(0) == 0xFF && byte(1) == 0xFE;
  const bool be = bytes.size() >= 2 && byte(0) == 0xFE && byte(1) == 0xFF;
  if (!le && !be) return std::string(bytes);
  if (bytes.size() % 2 != 0) {
    core::ThrowInput(source, 0, "", "UTF-16 text with an odd number of bytes");
  }
  std::string out;
  out.reserve(bytes.size() / 2);
  const auto unit = [&](std::size_t i) -> std::uint32_t {
    return le ? (byte(i) | (byte(i + 1) << 8)) : ((byte(i) << 8) | byte(i + 1));
  };
  for (std::size_t i = 2; i < bytes.size(); i += 2) {
    std::uint32_t code = unit(i);
    if (code >= 0xD800 && code <= 0xDBFF) {
      if (i + 2 >= bytes.size() || unit(i + 2) < 0xDC00 || unit(i + 2) > 0xDFFF) {
        core::ThrowInput(source, 0, "",
                         "invalid UTF-16: unpaired high surrogate at byte " + std::to_string(i));
      }
      code = 0x10000 + ((code - 0xD800) << 10) + (unit(i + 2) - 0xDC00);
      i += 2;
    } else if (code >= 0xDC00 && code <= 0xDFFF) {
      core::ThrowInput(source, 0, "",
                       "invalid UTF-16: unpaired low surrogate at byte " + std::to_string(i));
    }
    AppendUtf8(code, out);
  }
  return out;
}

TextGrid ParseTextGrid(std::string_view text, std::string_view source) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return Parser(text, source).Parse();
}

TextGrid ReadTextGrid(const std::filesystem::path& path) {
  const std::string bytes = core::ReadFile(path);
  const std::string source = path.string();
  return ParseTextGrid(DecodeTextGridBytes(bytes, source), source);
}

std::string FormatTextGrid(const TextGrid& grid) {
  using core::FormatNumber;
  std::string out;
  out += "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n";
  out += "xmin = " + FormatNumber(grid.xmin) + " \n";
  out += "xmax = " + FormatNumber(grid.xmax) + " \n";
  if (grid.tiers.empty()) {
    out += "tiers? <absent> \n";
    return out;
  }
  out += "tiers? <exists> \n";
  out += "size = " + std::to_string(grid.tiers.size()) + " \n";
  out += "item []: \n";
  for (std::size_t t = 0; t < grid.tiers.size(); ++t) {
    const Tier& tier = grid.tiers[t];
    out += "    item [" + std::to_string(t + 1) + "]:\n";
    out += std::string("        class = \"") + (tier.is_interval ? "IntervalTier" : "TextTier") +
           "\" \n";
    out += "        name = " + Quote(tier.name) + " \n";
    out += "        xmin = " + FormatNumber(tier.xmin) + " \n";
    out += "        xmax = " + FormatNumber(tier.xmax) + " \n";
    const std::string kind = tier.is_interval ? "intervals" : "points";
    out += "        " + kind + ": size = " + std::to_string(tier.intervals.size()) + " \n";
    for (std::size_t i = 0; i < tier.intervals.size(); ++i) {
      const Interval& interval = tier.intervals[i];
      out += "        " + kind + " [" + std::to_string(i + 1) + "]:\n";
      if (tier.is_interval) {
        out += "            xmin = " + FormatNumber(interval.xmin) + " \n";
        out += "            xmax = " + FormatNumber(interval.xmax) + " \n";
        out += "            text = " + Quote(interval.text) + " \n";
      } else {
        out += "            number = " + FormatNumber(interval.xmin) + " \n";
        out += "            mark = " + Quote(interval.text) + " \n";
      }
    }
  }
  return out;
}

void WriteTextGrid(const std::filesystem::path& path, const TextGrid& grid) {
  core::WriteFileAtomically(path, FormatTextGrid(grid));
}

}  // namespace plavis::corpora
