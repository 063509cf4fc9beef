#pragma once
// The files of `plavis tracking robustness` drawn from robustness.json alone (so that the page,
// the table and the numbers cannot disagree): robustness.tsv (one row per look, factor, level
// and kind), the curves (analysis/plot.h line plots: the median and the p90 of the 3D RMS
// error against each factor, one line per appearance model) and index.html with the curves.

#include <filesystem>
#include <string>
#include <vector>

#include "core/json.h"
#include "corpora/study/study_report.h"

namespace plavis::study {

/// The header and rows of robustness.tsv: look, factor, level, kind, frames, rms_median_mm,
/// rms_p90_mm, rms_max_mm, frames_above_3mm, translation_median_mm, rotation_median_deg,
/// evals_mean, frames_at_budget (numbers in %.6g; "nan" for a missing value).
std::string RobustnessTsv(const core::Json& robustness);

/// Per look and factor: figures/<look>-<factor>-median.svg and figures/<look>-<factor>-p90.svg.
std::vector<StudyFigure> RobustnessFigures(const core::Json& robustness);

/// The page: the settings, the curves and the table, each take linked.
std::string RenderRobustnessHtml(const core::Json& robustness,
                                 const std::vector<StudyFigure>& figures);

/// Writes `dir`/robustness.json, robustness.tsv, index.html and figures/*.svg (into a folder
/// being built: the caller makes the whole folder atomic).
void WriteRobustnessReport(const std::filesystem::path& dir, const core::Json& robustness);

}  // namespace plavis::study
