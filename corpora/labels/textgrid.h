#pragma once
// Praat TextGrid files: the phoneme segmentations of the corpora (docs/STIMULI-AUDIO.md,
// "TextGrids"). Reads the long ("ooTextFile" full) and the short text formats, in
// UTF-8 (with or without BOM) or UTF-16 with a BOM; writes the long format in UTF-8.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace plavis::corpora {

/// One labelled interval of a tier, seconds. A point of a point tier ("TextTier") is stored as
/// an interval with xmin == xmax and its mark in `text`.
struct Interval {
  double xmin = 0;
  double xmax = 0;
  std::string text;
};

/// One tier. Interval tiers cover [xmin, xmax] with contiguous intervals; point tiers hold
/// their points in time order.
struct Tier {
  std::string name;
  bool is_interval = true;  ///< false: a point tier ("TextTier")
  double xmin = 0;
  double xmax = 0;
  std::vector<Interval> intervals;  ///< points as intervals with xmin == xmax
};

/// A whole TextGrid: its time domain and its tiers in file order.
struct TextGrid {
  double xmin = 0;
  double xmax = 0;
  std::vector<Tier> tiers;

  /// The first tier with this name, or nullptr.
  const Tier* Find(std::string_view name) const;
};

/// Parses a TextGrid in the long or the short text format (both are read by the same token
/// reader, as Praat itself does: labels such as `xmin =` and indices such as `[3]` are
/// skipped, strings, numbers and `<exists>` are read in order). `text` is UTF-8 (a UTF-8 BOM is
/// skipped; decode UTF-16 first with DecodeTextGridBytes). `source` names the input in errors.
/// Throws core::InputError naming `source`, the line and what was expected on malformed input,
/// on intervals that do not follow one another, or points out of time order.
TextGrid ParseTextGrid(std::string_view text, std::string_view source);

/// Converts the bytes of a file to UTF-8: UTF-16 LE or BE with a BOM is decoded, a UTF-8 BOM
/// is removed, anything else is returned as it is. Throws core::InputError naming `source` on
/// an invalid UTF-16 sequence (odd length, unpaired surrogate).
std::string DecodeTextGridBytes(std::string_view bytes, std::string_view source);

/// Reads and parses a TextGrid file (any of the encodings above). Errors name the file.
TextGrid ReadTextGrid(const std::filesystem::path& path);

/// The long text format, as Praat writes it ("ooTextFile", 4-space indentation, numbers in
/// their shortest round-trip decimal form, `"` doubled inside strings), UTF-8.
std::string FormatTextGrid(const TextGrid& grid);

/// Writes FormatTextGrid(grid) to `path` atomically (temporary name, then rename).
void WriteTextGrid(const std::filesystem::path& path, const TextGrid& grid);

}  // namespace plavis::corpora
