#pragma once
// `plavis evaluate`: reads the ground truth, the model, the tracks and the labels, evaluates
// (evaluation.h) and writes DIR/evaluation.{json,html} atomically.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/json.h"
#include "tracker/eval/evaluation.h"

namespace plavis::tracker {

struct EvaluateRequest {
  std::filesystem::path truth;  ///< trajectory TSV (docs/TRAJECTORIES.md), e.g. ground_truth.tsv
  std::filesystem::path model;  ///< model folder (plavis model build)
  std::vector<std::pair<std::string, std::filesystem::path>> tracks;  ///< name, trajectory TSV
  std::optional<std::filesystem::path> labels;  ///< Praat TextGrid with a phones tier
  std::filesystem::path out;                    ///< the output folder
  EvaluationOptions options;
};

/// "NAME=PATH" → (NAME, PATH). Throws core::InputError naming `option` when there is no '=',
/// an empty name or an empty path.
std::pair<std::string, std::filesystem::path> ParseTrackArgument(
    std::string_view argument, std::string_view option = "--track");

/// Runs the evaluation and writes the folder; returns evaluation.json's document. The modelling
/// error shown beside the tracks is the truth's `cost` column (the RMS residual of the model
/// inverted on the 3D points, per frame) when it has finite values, else the model's
/// build-report.json `viseme_rms_mm`. Throws core::InputError, naming the file, for: no track,
/// a repeated or reserved track name ("truth", "neutral", "modelling"), a folder that is not a
/// model folder, an unreadable trajectory or one without the model's parameters, a track of
/// another length, rate or start than the truth, labels that do not cover the truth or hold a
/// non-phoneme, an unwritable --out. Nothing is written then.
core::Json RunEvaluation(const EvaluateRequest& request);

}  // namespace plavis::tracker
