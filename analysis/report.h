#pragma once
// The analysis report: a self-contained HTML page with inline SVG figures, drawn from the
// summary JSON (so the report and summary.json can never disagree), and the output folder.

#include <filesystem>
#include <string>
#include <vector>

#include "core/json.h"

namespace plavis::analysis {

/// Renders report.html from a summary produced by SummarizeLog or SummarizeTables.
std::string RenderReport(const core::Json& summary);

/// The top-level <svg>…</svg> elements of a page, in order (nested <svg> stay inside theirs).
std::vector<std::string> TopLevelSvgs(const std::string& html);

/// Writes DIR/report.html, DIR/summary.json, DIR/confusion/*.tsv (one count table per group
/// and per pooled condition, rows = stimulus unless `thesis_orientation`) and DIR/figures/NN.svg
/// (the report's figures, in the page's order, as standalone SVG files) atomically: the
/// folder is built under a temporary name and renamed into place, so a failure never leaves a
/// half-written report.
void WriteReportFolder(const core::Json& summary, const std::filesystem::path& dir,
                       bool thesis_orientation);

}  // namespace plavis::analysis
