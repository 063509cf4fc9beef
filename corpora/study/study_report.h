#pragma once
// study.html and its figures, drawn from study.json alone (so that the page and the numbers
// cannot disagree): the thesis's figures beside the measured ones, the ranking, the project's
// targets, and per look the held-out visemes (thesis fig. 4.1, 4.7) and the sentences (fig.
// 4.4, 4.5) as box plots with the neutral-posture baseline and the modelling error, each
// sentence's evaluation page linked.

#include <filesystem>
#include <string>
#include <vector>

#include "core/json.h"

namespace plavis::study {

/// One figure of the page: its file under the study folder (figures/<name>.svg) and its SVG.
struct StudyFigure {
  std::string file;
  std::string title;
  std::string svg;
};

/// The figures of study.json (analysis/plot.h box plots): per look, visemes-<look>.svg (known
/// pose) and visemes-estimated-<look>.svg (neutral, each kind, modelling), sentences-centres-
/// <look>.svg and sentences-frames-<look>.svg, lips-<look>.svg (|A′| |B′| |Pi| |Ps| at the
/// acoustic centres, one panel each).
std::vector<StudyFigure> StudyFigures(const core::Json& study);

/// The page, with the figures inline.
std::string RenderStudyHtml(const core::Json& study, const std::vector<StudyFigure>& figures);

/// Writes `dir`/study.json, study.html and figures/*.svg (into a folder being built: the
/// caller makes the whole study atomic). Throws core::Error when a file cannot be written.
void WriteStudyReport(const std::filesystem::path& dir, const core::Json& study);

}  // namespace plavis::study
