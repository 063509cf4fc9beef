#pragma once
// The input of the response-log harnesses (response_log_fuzz.cc, log_summary_fuzz.cc): the
// first byte chooses the format and the reader's options, the rest is the file.

#include <cstdint>
#include <filesystem>

#include "analysis/features.h"
#include "analysis/response_log.h"
#include "tests/fuzz/fuzz_input.h"

namespace plavis::fuzz {

struct LogInput {
  std::filesystem::path path;  ///< the log, written to the scratch folder
  analysis::LogOptions options;
  bool by_participant = false;  ///< participant and session kept as key columns
};

/// Bit 0: CSV instead of TSV; 1: participant and session as keys; 2: McGurk trials included;
/// 3: the video consonant as the stimulus; 4: practice trials included. Needs size ≥ 1.
inline LogInput DecodeLogInput(const std::uint8_t* data, std::size_t size) {
  const std::uint8_t mode = data[0];
  LogInput input;
  input.path = WriteScratch((mode & 1) ? "log.csv" : "log.tsv", AsText(data + 1, size - 1));
  input.options.quiet = true;
  input.by_participant = mode & 2;
  if (input.by_participant) input.options.extra_keys = {"participant", "session"};
  if (mode & 4) input.options.selection.include_incongruent = true;
  if (mode & 8) input.options.selection.stimulus = analysis::StimulusSide::kVideo;
  if (mode & 16) input.options.selection.include_practice = true;
  return input;
}

/// The French consonant inventory of corpora/data, read once.
inline const analysis::FeatureTable& Inventory() {
  static const analysis::FeatureTable inventory =
      analysis::FeatureTable::Read(PLAVIS_FUZZ_CONSONANTS_TSV);
  return inventory;
}

/// The decoded log read as `plavis analyze log` reads it (throws InputError for a bad log).
inline analysis::LogCube ReadLog(const LogInput& input) {
  return analysis::ReadResponseLog(input.path.string(), Inventory(), input.options);
}

}  // namespace plavis::fuzz
