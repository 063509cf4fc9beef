#pragma once
// Data files compiled into the plavis executable (cli/CMakeLists.txt), so that the defaults
// work from any folder: the French consonant inventory and the thesis's table 5.3.

#include <optional>
#include <string_view>

namespace plavis::cli {

/// Bytes of an embedded file by key ("consonants-fr.tsv", "thesis-table5.3-plf.tsv", ...).
std::optional<std::string_view> EmbeddedData(std::string_view key);

}  // namespace plavis::cli
