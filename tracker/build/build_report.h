#pragma once
// The model folder a build writes (docs/FORMATS.md "Model folder") and its readable report
// (thesis 1.6: table 1.1, fig. 1.6-1.8).

#include <filesystem>

namespace plavis::tracker {

struct BuildResult;  // model_builder.h
struct SessionData;  // session_reader.h

/// Writes MODEL/: the shape model (model.json, mean.tsv, modes.tsv), the face mesh
/// (mesh.tsv), build-report.json, build-report.html and nomograms/*.png — atomically.
void WriteModelFolder(const BuildResult& result, const SessionData& session,
                      const std::filesystem::path& dir);

}  // namespace plavis::tracker
