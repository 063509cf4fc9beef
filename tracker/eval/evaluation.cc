#include "tracker/eval/evaluation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "analysis/plot.h"
#include "analysis/summary.h"
#include "core/error.h"
#include "core/text.h"
#include "tracker/eval/geometric_trees.h"
#include "tracker/eval/posture_error.h"

namespace plavis::tracker {
namespace {

using core::Json;

/// The truth's postures and lips, computed once.
struct Context {
  const ShapeModel& model;
  LipLandmarks lips;
  const Trajectory& truth;
  std::vector<Eigen::VectorXd> postures;
  std::vector<LipDescriptors> truth_lips;
};

/// One track's per-frame values.
struct FrameSeries {
  std::vector<double> rms, world_rms, translation, rotation;
  std::array<std::vector<double>, 4> lips, lip_errors;  // A' B' Pi Ps: values, track − truth
  std::vector<Eigen::VectorXd> postures;
  std::vector<std::vector<double>> parameter_errors;  // [parameter][frame], σ
};

FrameSeries Compute(const Context& c, const Trajectory& track) {
  FrameSeries s;
  const std::size_t params = c.model.parameter_names().size();
  s.parameter_errors.resize(params);
  for (std::size_t k = 0; k < track.frames.size(); ++k) {
    const TrajectoryFrame& f = track.frames[k];
    const TrajectoryFrame& g = c.truth.frames[k];
    s.postures.push_back(c.model.Synthesize(f.alpha));
    s.rms.push_back(PostureRms(s.postures.back(), c.postures[k]));
    s.world_rms.push_back(WorldRms(c.model, f.alpha, f.pose, g.alpha, g.pose));
    const PoseError pose = ComparePoses(f.pose, g.pose);
    s.translation.push_back(pose.translation_mm);
    s.rotation.push_back(pose.rotation_deg);
    const LipDescriptors lips = MeasurePostureLips(s.postures.back(), c.lips);
    for (int d = 0; d < 4; ++d) {
      s.lips[d].push_back(lips[d]);
      s.lip_errors[d].push_back(lips[d] - c.truth_lips[k][d]);
    }
    for (std::size_t p = 0; p < params; ++p) {
      s.parameter_errors[p].push_back(f.alpha[static_cast<Eigen::Index>(p)] -
                                      g.alpha[static_cast<Eigen::Index>(p)]);
    }
  }
  return s;
}

std::vector<double> Pick(const std::vector<double>& values, const std::vector<int>* frames) {
  if (frames == nullptr) return values;
  std::vector<double> picked;
  for (int k : *frames) picked.push_back(values[static_cast<std::size_t>(k)]);
  return picked;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::nan("") : analysis::plot::Quantile(v, 0.5);
}

double Rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? std::nan("") : std::sqrt(s / static_cast<double>(v.size()));
}

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

/// rms_mm, lip_mm (median |error|) and lip_rms_mm over all frames or a subset.
Json ErrorSummary(const FrameSeries& s, const std::vector<int>* frames) {
  Json j;
  j["samples"] = frames ? frames->size() : s.rms.size();
  j["rms_mm"] = SummaryStats(Pick(s.rms, frames));
  Json median = Json::object(), rms = Json::object();
  for (int d = 0; d < 4; ++d) {
    std::vector<double> e = Pick(s.lip_errors[d], frames);
    rms[kLipDescriptorKeys[d]] = Number(Rms(e));
    for (double& x : e) x = std::abs(x);
    median[kLipDescriptorKeys[d]] = Number(Median(e));
  }
  j["lip_mm"] = median;
  j["lip_rms_mm"] = rms;
  return j;
}

/// Frames of the vowel and the consonant samples, and of all of them.
struct SampleFrames {
  std::vector<int> all, vowels, consonants;
};
SampleFrames FramesOf(const std::vector<PhoneSample>& phones) {
  SampleFrames f;
  for (const PhoneSample& p : phones) {
    f.all.push_back(p.frame);
    (p.vowel ? f.vowels : f.consonants).push_back(p.frame);
  }
  return f;
}

/// At the centres: all phones, vowels, consonants, and each phoneme (labels' order).
Json CentresJson(const FrameSeries& s, const SampleFrames& f,
                 const std::vector<PhoneSample>& phones) {
  Json j = ErrorSummary(s, &f.all);
  j["vowels"] = ErrorSummary(s, &f.vowels);
  j["consonants"] = ErrorSummary(s, &f.consonants);
  std::vector<std::string> order;
  std::vector<std::vector<int>> frames;
  for (const PhoneSample& p : phones) {
    const auto it = std::find(order.begin(), order.end(), p.phone);
    if (it == order.end()) {
      order.push_back(p.phone);
      frames.push_back({p.frame});
    } else {
      frames[static_cast<std::size_t>(it - order.begin())].push_back(p.frame);
    }
  }
  Json per = Json::object();
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Json e = ErrorSummary(s, &frames[i]);
    per[order[i]] = {{"samples", e["samples"]}, {"rms_mm", e["rms_mm"]}, {"lip_mm", e["lip_mm"]}};
  }
  j["per_phoneme"] = per;
  return j;
}

Json PerFrame(const FrameSeries& s) {
  Json j;
  j["rms_mm"] = s.rms;
  for (int d = 0; d < 4; ++d) j[kLipDescriptorKeys[d]] = s.lips[d];
  return j;
}

Json TrackJson(const Context& c, const NamedTrajectory& track, const FrameSeries& s,
               const std::optional<SampleFrames>& samples, const std::vector<PhoneSample>& phones) {
  Json j;
  j["file"] = track.file;
  j["frames"] = track.trajectory.frames.size();
  Json all = ErrorSummary(s, nullptr);
  j["rms_mm"] = all["rms_mm"];
  j["lip_mm"] = all["lip_mm"];
  std::vector<double> evals, costs;
  for (const auto& f : track.trajectory.frames) {
    evals.push_back(f.evals);
    if (std::isfinite(f.cost)) costs.push_back(f.cost);
  }
  const Json e = SummaryStats(evals);
  j["evals_per_frame"] = {{"mean", e["mean"]}, {"median", e["median"]}};
  j["lip_rms_mm"] = all["lip_rms_mm"];
  Json params = Json::object();
  for (std::size_t p = 0; p < s.parameter_errors.size(); ++p) {
    params[c.model.parameter_names()[p]] = Number(Rms(s.parameter_errors[p]));
  }
  j["parameter_rms_sigma"] = params;
  j["cost_median"] = costs.empty() ? Json(nullptr) : Json(Median(costs));
  j["pose"] = {{"translation_mm", SummaryStats(s.translation)},
               {"rotation_deg", SummaryStats(s.rotation)},
               {"world_rms_mm", SummaryStats(s.world_rms)}};
  if (samples) j["acoustic_centres"] = CentresJson(s, *samples, phones);
  j["per_frame"] = PerFrame(s);
  return j;
}

Json TreeJson(const GeometricTree& t) {
  Json j = analysis::DendrogramToJson(t.tree);
  j["linkage"] = "ward.D2";
  Json classes = Json::object();
  for (std::size_t i = 0; i < t.tree.labels.size(); ++i) classes[t.tree.labels[i]] = t.classes[i];
  j["classes"] = classes;
  j["samples"] = t.sample_counts;
  Json d = Json::array();
  for (Eigen::Index r = 0; r < t.dissimilarity.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index k = 0; k < t.dissimilarity.cols(); ++k) row.push_back(t.dissimilarity(r, k));
    d.push_back(row);
  }
  j["dissimilarity_mm"] = d;
  return j;
}

/// The vowel and consonant trees of one set of postures.
void AddTrees(Json& trees, const std::string& name, const std::vector<Eigen::VectorXd>& postures,
              const std::vector<PhoneSample>& phones, const EvaluationOptions& options) {
  for (const bool vowels : {true, false}) {
    std::vector<std::string> labels;
    std::vector<Eigen::VectorXd> sampled;
    for (const PhoneSample& p : phones) {
      if (p.vowel != vowels) continue;
      labels.push_back(p.phone);
      sampled.push_back(postures[static_cast<std::size_t>(p.frame)]);
    }
    const auto tree = BuildGeometricTree(
        labels, sampled, vowels ? options.vowel_classes : options.consonant_classes);
    trees[vowels ? "vowels" : "consonants"][name] = tree ? TreeJson(*tree) : Json(nullptr);
  }
}

Json TruthJson(const Context& c, const NamedTrajectory& named) {
  const Trajectory& truth = named.trajectory;
  const double fps = truth.frames.size() > 1 ? truth.FrameRate() : 0;
  Json j = {{"file", named.file}, {"frames", truth.frames.size()}, {"fps", Number(fps)}};
  std::vector<double> times;
  for (const auto& f : truth.frames) times.push_back(f.time_s);
  j["per_frame"]["time_s"] = times;
  for (int d = 0; d < 4; ++d) {
    std::vector<double> v;
    for (const auto& l : c.truth_lips) v.push_back(l[d]);
    j["per_frame"][kLipDescriptorKeys[d]] = v;
  }
  return j;
}

Json ModelJson(const Context& c, const std::string& folder) {
  const char* keys[6] = {"corner_right", "corner_left", "inner_upper",
                         "inner_lower",  "upper_front", "lower_front"};
  Json landmarks;
  for (int k = 0; k < 6; ++k) landmarks[keys[k]] = c.lips.names[static_cast<std::size_t>(k)];
  return {{"folder", folder}, {"points", c.model.point_count()}, {"lip_landmarks", landmarks}};
}

Json LabelsJson(const EvaluationInput& input, const EvaluationOptions& options) {
  if (!input.labels_file) return nullptr;
  Json labels = {{"file", *input.labels_file}, {"tier", options.centres.tier}};
  Json phones = Json::array(), intervals = Json::array();
  for (const PhoneSample& p : input.phones) {
    phones.push_back({{"phone", p.phone},
                      {"vowel", p.vowel},
                      {"start_s", p.start_s},
                      {"end_s", p.end_s},
                      {"centre_s", p.centre_s},
                      {"frame", p.frame}});
  }
  for (const auto& i : input.intervals) {
    intervals.push_back({{"start_s", i.start_s}, {"end_s", i.end_s}, {"text", i.text}});
  }
  labels["phones"] = phones;
  labels["intervals"] = intervals;
  return labels;
}

void CheckAgainstTruth(const NamedTrajectory& track, const NamedTrajectory& truth) {
  const auto& a = track.trajectory.frames;
  const auto& b = truth.trajectory.frames;
  if (a.size() != b.size()) {
    throw core::InputError(core::Format("%s: %zu frames, but the truth %s has %zu",
                                        track.file.c_str(), a.size(), truth.file.c_str(),
                                        b.size()));
  }
  if (a.empty()) throw core::InputError(truth.file + ": no frame");
  if (a.size() > 1) {
    const double ra = track.trajectory.FrameRate(), rb = truth.trajectory.FrameRate();
    if (std::abs(ra - rb) > 1e-6 * rb) {
      throw core::InputError(core::Format("%s: %.6g frames/s, but the truth %s has %.6g",
                                          track.file.c_str(), ra, truth.file.c_str(), rb));
    }
    if (std::abs(a.front().time_s - b.front().time_s) > 0.5 / rb) {
      throw core::InputError(core::Format("%s: starts at %.6g s, but the truth %s at %.6g s",
                                          track.file.c_str(), a.front().time_s, truth.file.c_str(),
                                          b.front().time_s));
    }
  }
}

}  // namespace

void EvaluationOptions::Check() const {
  if (consonant_classes < 1) {
    throw core::InputError("evaluation option 'consonant_classes': expected ≥ 1");
  }
  if (vowel_classes < 1) throw core::InputError("evaluation option 'vowel_classes': expected ≥ 1");
}

Json SummaryStats(std::vector<double> values) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  if (values.empty())
    return {{"median", nullptr}, {"p90", nullptr}, {"max", nullptr}, {"mean", nullptr}};
  std::sort(values.begin(), values.end());
  double sum = 0;
  for (double v : values) sum += v;
  return {{"median", analysis::plot::Quantile(values, 0.5)},
          {"p90", analysis::plot::Quantile(values, 0.9)},
          {"max", values.back()},
          {"mean", sum / static_cast<double>(values.size())}};
}

Json Evaluate(const ShapeModel& model, const EvaluationInput& input,
              const EvaluationOptions& options) {
  options.Check();
  for (const auto& t : input.tracks) CheckAgainstTruth(t, input.truth);
  if (input.truth.trajectory.frames.empty())
    throw core::InputError(input.truth.file + ": no frame");
  Context c{model, FindLipLandmarks(model, options.lips), input.truth.trajectory, {}, {}};
  for (const auto& f : c.truth.frames) {
    c.postures.push_back(model.Synthesize(f.alpha));
    c.truth_lips.push_back(MeasurePostureLips(c.postures.back(), c.lips));
  }
  const std::optional<SampleFrames> samples =
      input.labels_file ? std::optional<SampleFrames>(FramesOf(input.phones)) : std::nullopt;

  Json j;
  j["format"] = "plavis-evaluation-1";
  j["truth"] = TruthJson(c, input.truth);
  j["model"] = ModelJson(c, input.model_folder);
  // The neutral posture (α = 0, the tracker's start) with the truth's head pose.
  Trajectory neutral = input.truth.trajectory;
  for (auto& f : neutral.frames) f.alpha.setZero();
  const FrameSeries neutral_series = Compute(c, neutral);
  Json neutral_json = ErrorSummary(neutral_series, nullptr);
  if (samples) {
    neutral_json["acoustic_centres"] = CentresJson(neutral_series, *samples, input.phones);
  }
  neutral_json["per_frame"] = {{"rms_mm", neutral_series.rms}};
  j["neutral"] = neutral_json;
  j["modelling"] = input.modelling_error_mm.empty()
                       ? Json(nullptr)
                       : Json{{"source", input.modelling_source},
                              {"rms_mm", SummaryStats(input.modelling_error_mm)},
                              {"values", input.modelling_error_mm}};

  j["labels"] = LabelsJson(input, options);

  Json tracks = Json::object();
  Json trees = Json::object();
  if (samples) AddTrees(trees, "truth", c.postures, input.phones, options);
  for (const auto& t : input.tracks) {
    const FrameSeries s = Compute(c, t.trajectory);
    tracks[t.name] = TrackJson(c, t, s, samples, input.phones);
    if (samples) AddTrees(trees, t.name, s.postures, input.phones, options);
  }
  j["tracks"] = tracks;
  j["trees"] = samples ? trees : Json(nullptr);
  return j;
}

}  // namespace plavis::tracker
