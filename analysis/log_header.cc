#include "analysis/log_header.h"

#include <algorithm>
#include <string_view>

#include "analysis/response_log.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis {

int LogHeader::Column(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

std::string LogHeader::List() const {
  std::string list;
  for (const auto& name : names) list += (list.empty() ? "" : ", ") + name;
  return list;
}

LogHeader ReadLogHeader(core::LineReader& reader, core::FieldSplitter& splitter,
                        const std::string& source) {
  std::vector<std::string_view> fields;
  std::string split_error;
  std::string_view line;
  if (!reader.Next(line)) throw core::InputError(source + ": empty file (expected a header)");
  if (!splitter.Split(line, fields, &split_error)) core::ThrowInput(source, 1, {}, split_error);
  LogHeader header;
  for (const auto f : fields) header.names.emplace_back(core::Trim(f));
  for (const auto& required : kRequiredLogColumns) {
    if (header.Column(required) < 0) {
      core::ThrowInput(
          source, 1, {},
          "missing required column '" + required + "' (the header has: " + header.List() + ")");
    }
  }
  header.participant = header.Column("participant");
  header.session = header.Column("session");
  header.trial = header.Column("trial");
  header.audio = header.Column("audio_consonant");
  header.video = header.Column("video_consonant");
  header.response = header.Column("response");
  header.practice = header.Column("practice");
  header.rt = header.Column("rt_ms");
  header.snr = header.Column("snr_db");
  return header;
}

std::vector<std::string> KeyColumnsOf(const LogHeader& header,
                                      const std::vector<std::string>& extra_keys,
                                      const std::string& source) {
  std::vector<std::string> keys;
  for (const auto& column : kBuiltInKeyColumns) {
    if (header.Column(column) >= 0) keys.push_back(column);
  }
  for (const auto& extra : extra_keys) {
    if (header.Column(extra) < 0) {
      core::ThrowInput(
          source, 1, {},
          "no column '" + extra + "' to group by (the log's columns: " + header.List() + ")");
    }
    if (std::find(keys.begin(), keys.end(), extra) == keys.end()) keys.push_back(extra);
  }
  return keys;
}

}  // namespace plavis::analysis
