#pragma once
// Paths in the study's documents: the study folder is built under a temporary name and renamed
// when complete (core::AtomicDirectory), so every path it records about its own files is
// written relative to the study folder, which stays true after the rename.

#include <filesystem>
#include <string>

#include "core/json.h"

namespace plavis::study {

/// `path` relative to `root` when it lies inside it ("sentences/beads/01"), else as given.
std::string RelativeTo(const std::filesystem::path& path, const std::filesystem::path& root);

/// Every string of `document` that contains `root` + "/" loses that prefix (recursively, in
/// objects and arrays): the evaluation documents name their input files by the paths they were
/// given, which lie in the temporary folder.
void RelativisePaths(core::Json& document, const std::filesystem::path& root);

}  // namespace plavis::study
