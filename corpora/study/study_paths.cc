#include "corpora/study/study_paths.h"

namespace plavis::study {
namespace fs = std::filesystem;

std::string RelativeTo(const fs::path& path, const fs::path& root) {
  const std::string p = path.lexically_normal().string();
  std::string r = root.lexically_normal().string();
  if (!r.empty() && r.back() != '/') r += '/';
  return p.compare(0, r.size(), r) == 0 ? p.substr(r.size()) : path.string();
}

void RelativisePaths(core::Json& document, const fs::path& root) {
  std::string prefix = root.lexically_normal().string();
  if (prefix.empty()) return;
  if (prefix.back() != '/') prefix += '/';
  if (document.is_string()) {
    std::string s = document.get<std::string>();
    for (std::size_t at = s.find(prefix); at != std::string::npos; at = s.find(prefix, at))
      s.erase(at, prefix.size());
    document = s;
    return;
  }
  if (document.is_object() || document.is_array()) {
    for (auto& item : document) RelativisePaths(item, root);
  }
}

}  // namespace plavis::study
