#pragma once
// The header of a response log (internal to the reader, response_log.cc): the columns it names,
// the required ones checked, and the key columns of the cube it is read into.

#include <string>
#include <vector>

#include "core/line_reader.h"

namespace plavis::analysis {

/// The header's column names (trimmed, in file order) and the fields of the columns the reader
/// uses (-1 when the log has no such column).
struct LogHeader {
  std::vector<std::string> names;
  int participant = -1, session = -1, trial = -1;
  int audio = -1, video = -1, response = -1;
  int practice = -1, rt = -1, snr = -1;

  /// The field of `name`, or -1.
  int Column(const std::string& name) const;
  /// "participant, session, ...": the names for messages.
  std::string List() const;
};

/// Reads the first line of `reader` as the header. Throws InputError naming `source` for an
/// empty file, a header the splitter refuses, or a missing required column
/// (kRequiredLogColumns; the message lists the header's columns).
LogHeader ReadLogHeader(core::LineReader& reader, core::FieldSplitter& splitter,
                        const std::string& source);

/// The key columns of the cube: the built-in ones the log has (kBuiltInKeyColumns), then each
/// of `extra_keys` not among them. Throws InputError naming `source` for an extra key that is
/// not a column of the log.
std::vector<std::string> KeyColumnsOf(const LogHeader& header,
                                      const std::vector<std::string>& extra_keys,
                                      const std::string& source);

}  // namespace plavis::analysis
