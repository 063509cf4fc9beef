#pragma once
// The objective evaluation of tracks against a ground truth (thesis chapter 4;
// docs/TRACKING-EVAL.md): per frame and per track, the 3D RMS error over all model points in the
// skull frame, the lip descriptors A', B', Pi, Ps and their errors, the neutral-posture baseline
// and the modelling error as references, sampling at the acoustic centres of the phonemes and the
// geometric confusion trees when labels are given. The result is one JSON document
// (evaluation.json, docs/FORMATS.md); the report (evaluation_report.h) is drawn from it.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/json.h"
#include "tracker/eval/acoustic_centres.h"
#include "tracker/eval/lip_descriptors.h"
#include "tracker/eval/time_plot.h"
#include "tracker/model/shape_model.h"
#include "tracker/model/trajectory.h"

namespace plavis::tracker {

struct EvaluationOptions {
  LipLandmarkOptions lips;
  AcousticCentreOptions centres;
  /// Classes cut from the geometric trees (R's cutree(k)): the thesis's 7 consonant classes of
  /// the ground truth (bilabials, labiodentals, dentals, [R], [l], {s z k g}, {S Z}) and 3 vowel
  /// classes (rounded, {i e E}, {a}) (section 4.2.2.3).
  int consonant_classes = 7;
  int vowel_classes = 3;
  /// Throws core::InputError naming the option unless both class counts are ≥ 1.
  void Check() const;
};

/// A trajectory and the file it came from (named in errors and in the JSON).
struct NamedTrajectory {
  std::string name;  ///< the track's name (a JSON key); "truth" for the ground truth
  std::string file;
  Trajectory trajectory;
};

/// Everything the evaluation needs, already read.
struct EvaluationInput {
  std::string model_folder;
  NamedTrajectory truth;
  std::vector<NamedTrajectory> tracks;
  /// Labels (optional): the file, the phones sampled at their centres, every interval of the
  /// tier (silences included) for the time plots.
  std::optional<std::string> labels_file;
  std::vector<PhoneSample> phones;
  std::vector<LabelledInterval> intervals;
  /// The modelling error (mm) to show beside the tracks, and where it comes from; empty: none.
  std::vector<double> modelling_error_mm;
  std::string modelling_source;
};

/// Checks that every track has the truth's frame count, rate and start (otherwise throws
/// core::InputError naming the track's and the truth's files), then evaluates (docs/
/// TRACKING-EVAL.md). Both trajectories must have the model's parameters.
core::Json Evaluate(const ShapeModel& model, const EvaluationInput& input,
                    const EvaluationOptions& options = {});

/// {"median", "p90", "max", "mean"} of finite values (R's quantile type 7); nulls when empty.
core::Json SummaryStats(std::vector<double> values);

}  // namespace plavis::tracker
