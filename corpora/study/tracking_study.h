#pragma once
// `plavis tracking study`: the thesis's chapter 4 on the virtual speaker (docs/TRACKING-STUDY.md).
// Held-out visemes (4.2.1, 4.3.1) and sentences (4.2.2, 4.3.2) × the appearance models × the looks,
// tracked and evaluated with the project's own tracker (tracker/track) and evaluation
// (tracker/eval), and one page that sets the figures beside the thesis's.
//
// STUDY/ (written atomically; docs/TRACKING-STUDY.md, docs/FORMATS.md):
//   study.json, study.html, figures/*.svg
//   session/, model/                       (only when the study filmed and built them)
//   visemes/<look>/truth.tsv, {known_pose,estimated_pose}/<kind>.tsv and eval/
//   sentences/<look>/<NN>/                 the take (plavis speaker record), <kind>.tsv, eval/

#include "core/json.h"
#include "corpora/study/study_options.h"

namespace plavis::study {

/// Runs the study and writes options.out; returns study.json's document. Progress on stderr
/// unless options.quiet. Throws core::InputError for bad options (StudyOptions::Check) or
/// material (a model or session folder of the wrong kind), or what the recording, tracking and
/// evaluation throw; nothing is left in options.out then (an existing folder stays as it was).
core::Json RunTrackingStudy(const StudyOptions& options);

}  // namespace plavis::study
