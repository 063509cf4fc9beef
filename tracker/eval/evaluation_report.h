#pragma once
// evaluation.html, drawn from evaluation.json alone (so the page and the numbers cannot
// disagree): the summary table, box plots of the 3D RMS error per track with the neutral
// posture and the modelling error (thesis fig. 4.1, 4.4, 4.7), box plots of the lip-descriptor
// errors (fig. 4.2, 4.5), time plots of lip width and opening over the phoneme labels (fig. 4.3,
// 4.10) and the geometric confusion trees (fig. 4.6).

#include <filesystem>
#include <string>

#include "core/json.h"

namespace plavis::tracker {

/// The page as one standalone HTML document (inline SVG figures).
std::string RenderEvaluationHtml(const core::Json& evaluation);

/// Writes DIR/evaluation.json and DIR/evaluation.html atomically (core::AtomicDirectory: a
/// failure leaves DIR as it was).
void WriteEvaluationFolder(const std::filesystem::path& dir, const core::Json& evaluation);

}  // namespace plavis::tracker
