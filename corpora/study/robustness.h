#pragma once
// `plavis tracking robustness` (docs/TRACKING.md, "Robustness curves"): the tracker's error against
// camera noise, a global illumination change and head motion. The first N of the thesis's
// sentences are recorded by the virtual speaker (speaker::WriteTake, as `plavis speaker record
// --sentence n --look L --model MODEL` does), once with the head at rest and once per level of
// head motion; the head-at-rest takes are tracked (tracker::TrackVideo, pose estimated) with
// every studied appearance model at every level of camera noise and of gain
// (TrackOptions::perturbation, as `plavis track --noise-sigma S --gain G --seed SEED` does), the
// head-motion takes unperturbed. Each track's 3D RMS error over all model points (skull frame,
// tracker::PostureRms) and head-pose error (tracker::ComparePoses) against the take's ground
// truth, every frame, pooled over the sentences per level.
//
// DIR/ (written atomically; docs/TRACKING-STUDY.md "Robustness", docs/FORMATS.md):
//   robustness.json, robustness.tsv, index.html, figures/<look>-<factor>-{median,p90}.svg
//   takes/<look>/<NN>-head<mm>/      the take, <kind>.tsv (unperturbed),
//                                     <kind>-noise<σ>.tsv, <kind>-gain<g>.tsv (head at rest)

#include "core/json.h"
#include "corpora/study/robustness_options.h"

namespace plavis::study {

/// Runs the curves and writes options.out; returns robustness.json's document. Progress on
/// stderr unless options.quiet. Throws core::InputError for bad options (RobustnessOptions::
/// Check) or a model folder without model.json or without an appearance model of a studied look
/// and kind (named, with the command that builds it), or what recording and tracking throw;
/// nothing is left in options.out then (an existing folder stays as it was).
core::Json RunRobustness(const RobustnessOptions& options);

}  // namespace plavis::study
