#pragma once
// The study's figures set beside the thesis's (chapter 4): what the thesis reports on its test
// visemes (fig. 4.1-4.2), its 77 sentences (fig. 4.4-4.5, section 4.2.2.1) and the
// teleconference look (fig. 4.7, 4.10), each with the value measured on the virtual speaker and
// a verdict; the ranking tex_lin < tex_cst < la_lin < la_cst, reproduced or not and, where not,
// by how much and how consistently across sentences; and the project's accuracy targets
// (docs/TRACKING-STUDY.md).

#include "core/json.h"

namespace plavis::study {

/// Verdicts of a comparison row.
inline constexpr const char* kAsThesis = "as in the thesis";
inline constexpr const char* kBetter = "better than the thesis";
inline constexpr const char* kWorse = "worse than the thesis";
inline constexpr const char* kNotAsThesis = "not as in the thesis";
inline constexpr const char* kNotStudied = "not studied here";
inline constexpr const char* kThesisDidNot = "not evaluated by the thesis";

/// "about x" in the thesis: within [x / 1.5, 1.5 x] as in the thesis; below, better (an error,
/// a cost) or worse (a share of successes, with `higher_is_better`).
const char* AboutVerdict(double measured, double about, bool higher_is_better = false);

/// From study.json's "visemes" and "sentences" sections (a look or kind not studied gives
/// rows marked kNotStudied): {"rows": [{id, figure, material, thesis, measured, verdict}],
/// "ranking": {look: {material: {thesis, measured, reproduced, pairs: [{better, worse,
/// medians, wins, of, verdict, why}]}}}, "targets": [{id, target, measured, met}]}.
/// Materials: "visemes" (known pose), "sentences_centres", "sentences_frames".
core::Json CompareWithThesis(const core::Json& study);

/// The thesis's ranking against the measured one, per look and material. Beads: the pairs
/// tex_lin < tex_cst < la_lin < la_cst (fig. 4.1, 4.4); teleconference: tex_lin < tex_cst and
/// la_lin < tex_cst (fig. 4.10; la_cst was not evaluated there). Each pair: both medians, on how
/// many visemes or sentences the first was better ("wins" of "of"), "reproduced", and "why"
/// when not (by how much and how consistently the order is reversed).
core::Json RankingJson(const core::Json& study);

/// The accuracy targets on the sentences (all frames): tex_lin median ≤ 1.0 mm
/// (beads), ≤ 1.3 mm (teleconference); la_lin ≤ 1.5 mm; tex_lin's lip descriptors within 1 mm
/// (median |error|); no tex_lin frame above 3 mm. [{id, target, look, value, met}].
core::Json TargetsJson(const core::Json& study);

}  // namespace plavis::study
