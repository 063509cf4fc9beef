#include "corpora/study/held_out_visemes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <unordered_map>

#include "core/error.h"
#include "core/text.h"
#include "corpora/study/image_fitter.h"
#include "corpora/study/study_parallel.h"
#include "corpora/study/study_paths.h"
#include "corpora/study/track_variant.h"
#include "tracker/build/calibration.h"
#include "tracker/build/tsv_table.h"
#include "tracker/eval/evaluate_files.h"
#include "tracker/eval/evaluation.h"
#include "tracker/eval/evaluation_report.h"
#include "tracker/model/trajectory.h"
#include "tracker/track/track_video.h"

namespace plavis::study {
namespace fs = std::filesystem;
using Json = core::Json;

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180;
/// The rate of the held-out visemes as a trajectory (any rate: docs/TRACKING-EVAL.md).
constexpr double kVisemeFps = 50;

/// One fit of one viseme.
struct VisemeFit {
  Eigen::VectorXd alpha;
  tracker::RigidMotion pose;
  double cost = 0;
  int evaluations = 0;
};
using FitTable = std::vector<std::vector<VisemeFit>>;  // [variant][viseme]

cv::Mat ReadBgr(const fs::path& image) {
  cv::Mat bgr = cv::imread(image.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw core::InputError(image.string() + ": not an image OpenCV can read");
  return bgr;
}

FitTable FitKnownPose(const VisemeStudyRequest& r, const tracker::ShapeModel& shape,
                      const tracker::Matrix34& P, const std::vector<HeldOutViseme>& visemes,
                      SharedProgress& progress) {
  const std::vector<TrackVariant> variants = TrackVariants(r.kinds, r.optimisers);
  FitTable fits(variants.size(), std::vector<VisemeFit>(visemes.size()));
  ParallelFor(static_cast<int>(variants.size()), r.threads, [&](int k) {
    ImageFitOptions options;
    options.method = variants[k].optimiser;
    KnownPoseFitter fitter(shape, r.material.model, r.look, variants[k].kind, P, options);
    for (std::size_t v = 0; v < visemes.size(); ++v) {
      const tracker::NelderMeadResult fit = fitter.Fit(ReadBgr(visemes[v].image), visemes[v].pose);
      fits[k][v] = {fit.x, visemes[v].pose, fit.f, fit.evaluations};
      progress.Step();
    }
  });
  return fits;
}

/// Each image as a one-frame video of its own folder, tracked by TrackVideo.
FitTable FitEstimatedPose(const VisemeStudyRequest& r, const std::vector<HeldOutViseme>& visemes,
                          const fs::path& calibration, SharedProgress& progress) {
  const fs::path scratch = r.out / ".frames";
  std::vector<fs::path> folders;
  for (std::size_t v = 0; v < visemes.size(); ++v) {
    folders.push_back(scratch / core::Format("%03zu", v));
    fs::create_directories(folders.back());
    fs::copy_file(visemes[v].image, folders.back() / visemes[v].image.filename());
  }
  const std::vector<TrackVariant> variants = TrackVariants(r.kinds, r.optimisers);
  FitTable fits(variants.size(), std::vector<VisemeFit>(visemes.size()));
  ParallelFor(static_cast<int>(variants.size()), r.threads, [&](int k) {
    tracker::TrackOptions o;
    o.kind = variants[k].kind;
    o.method = variants[k].optimiser;
    o.look = r.look;
    o.search = r.search;
    o.quiet = true;
    for (std::size_t v = 0; v < visemes.size(); ++v) {
      const tracker::TrackResult t =
          tracker::TrackVideo(folders[v], r.material.model, calibration, o);
      const tracker::TrajectoryFrame& f = t.trajectory.frames.front();
      fits[k][v] = {f.alpha, f.pose, f.cost, f.evals};
      progress.Step();
    }
  });
  fs::remove_all(scratch);
  return fits;
}

tracker::Trajectory AsTrajectory(const std::vector<std::string>& parameters,
                                 const std::vector<VisemeFit>& fits) {
  tracker::Trajectory t;
  t.parameters = parameters;
  for (std::size_t v = 0; v < fits.size(); ++v) {
    tracker::TrajectoryFrame f;
    f.time_s = static_cast<double>(v) / kVisemeFps;
    f.frame = static_cast<int>(v);
    f.alpha = fits[v].alpha;
    f.pose = fits[v].pose;
    f.cost = fits[v].cost;
    f.evals = fits[v].evaluations;
    t.frames.push_back(f);
  }
  return t;
}

/// Writes DIR/<kind>.tsv and evaluates them against the truth into DIR/eval/.
Json EvaluateProtocol(const VisemeStudyRequest& r, const std::vector<std::string>& parameters,
                      const FitTable& fits, const fs::path& truth, const fs::path& dir) {
  tracker::EvaluateRequest e;
  e.truth = truth;
  e.model = r.material.model;
  e.out = dir / "eval";
  const std::vector<TrackVariant> variants = TrackVariants(r.kinds, r.optimisers);
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const std::string& name = variants[k].name;
    tracker::WriteTrajectory(AsTrajectory(parameters, fits[k]), dir / (name + ".tsv"));
    e.tracks.emplace_back(name, dir / (name + ".tsv"));
  }
  Json evaluation = tracker::RunEvaluation(e);
  RelativisePaths(evaluation, r.root);
  tracker::WriteEvaluationFolder(e.out, evaluation);
  return evaluation;
}

std::vector<double> Numbers(const Json& array) {
  std::vector<double> v;
  for (const Json& x : array) v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return v;
}

}  // namespace

std::vector<HeldOutViseme> ReadHeldOutVisemes(const fs::path& session, const fs::path& model,
                                              const std::string& look,
                                              const std::vector<std::string>& parameters) {
  std::vector<std::string> required = {"viseme", "split", "tx", "ty",    "tz",
                                       "rx",     "ry",    "rz", "rms_mm"};
  required.insert(required.end(), parameters.begin(), parameters.end());
  const tracker::TsvTable training(model / "appearance" / look / "training.tsv", required);
  const fs::path look_dir = session / "tracking" / look;
  const tracker::TsvTable images(look_dir / "visemes.tsv", {"viseme", "image"});
  std::unordered_map<std::string, fs::path> image_of;
  for (std::size_t r = 0; r < images.size(); ++r)
    image_of[images.At(r, "viseme")] = look_dir / images.At(r, "image");
  std::vector<HeldOutViseme> out;
  for (std::size_t r = 0; r < training.size(); ++r) {
    const std::string& split = training.At(r, "split");
    if (split != "test" && split != "train") training.Fail(r, "split", "expected train or test");
    if (split != "test") continue;
    HeldOutViseme v;
    v.name = training.At(r, "viseme");
    const auto it = image_of.find(v.name);
    if (it == image_of.end())
      training.Fail(r, "viseme", "'" + v.name + "' has no image in " + images.name());
    if (!fs::is_regular_file(it->second))
      training.Fail(r, "viseme", "no image file " + it->second.string());
    v.image = it->second;
    v.alpha.resize(static_cast<Eigen::Index>(parameters.size()));
    for (std::size_t p = 0; p < parameters.size(); ++p)
      v.alpha[static_cast<Eigen::Index>(p)] = training.Number(r, parameters[p]);
    v.pose.t = {training.Number(r, "tx"), training.Number(r, "ty"), training.Number(r, "tz")};
    v.pose.r = {training.Number(r, "rx") * kRadPerDeg, training.Number(r, "ry") * kRadPerDeg,
                training.Number(r, "rz") * kRadPerDeg};
    v.rms_mm = training.Number(r, "rms_mm");
    out.push_back(std::move(v));
  }
  if (out.size() < 2) {
    throw core::InputError(training.name() + ": " + std::to_string(out.size()) +
                           " held-out visemes (split = test); the study needs at least 2");
  }
  return out;
}

Json SummariseVisemeEvaluation(const Json& evaluation, const std::vector<std::string>& visemes,
                               const std::vector<std::string>& kinds) {
  const std::vector<double> modelling = Numbers(evaluation.at("modelling").at("values"));
  double mean = 0;
  for (double m : modelling) mean += m / static_cast<double>(modelling.size());
  Json tracks = Json::object();
  for (const std::string& kind : kinds) {
    const Json& t = evaluation.at("tracks").at(kind);
    const std::vector<double> rms = Numbers(t.at("per_frame").at("rms_mm"));
    std::vector<std::size_t> order(rms.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return rms[a] > rms[b]; });
    std::vector<std::string> worst;
    for (std::size_t i = 0; i < std::min<std::size_t>(3, order.size()); ++i)
      worst.push_back(visemes[order[i]]);
    const auto below = std::count_if(rms.begin(), rms.end(), [&](double x) { return x < mean; });
    tracks[kind] = {
        {"values", rms},
        {"rms_mm", t.at("rms_mm")},
        {"below_modelling", static_cast<double>(below) / static_cast<double>(rms.size())},
        {"worst", worst},
        {"lip_rms_mm", t.at("lip_rms_mm")},
        {"lip_mm", t.at("lip_mm")},
        {"parameter_rms_sigma", t.at("parameter_rms_sigma")},
        {"evals_per_frame", t.at("evals_per_frame")}};
  }
  return {{"tracks", tracks}, {"modelling_mean_mm", mean}};
}

Json StudyHeldOutVisemes(const VisemeStudyRequest& r) {
  // 1. The truth of the held-out visemes and the look's camera, calibrated by DLT.
  const tracker::ShapeModel shape = tracker::LoadShapeModel(r.material.model);
  const std::vector<std::string>& parameters = shape.parameter_names();
  const std::vector<HeldOutViseme> visemes =
      ReadHeldOutVisemes(r.material.session, r.material.model, r.look, parameters);
  const fs::path calibration = r.material.session / "tracking" / r.look / "calibration";
  const tracker::CalibrationResult camera = tracker::Calibrate(
      "tracking camera " + calibration.string(), tracker::ReadCalibrationFolder(calibration));
  std::vector<VisemeFit> truth_rows;
  std::vector<std::string> names, kinds;
  for (const HeldOutViseme& v : visemes) {
    truth_rows.push_back({v.alpha, v.pose, v.rms_mm, 0});
    names.push_back(v.name);
  }
  const std::vector<TrackVariant> variants = TrackVariants(r.kinds, r.optimisers);
  kinds = VariantNames(variants);  // the tracks' names
  fs::create_directories(r.out);
  tracker::WriteTrajectory(AsTrajectory(parameters, truth_rows), r.out / "truth.tsv");

  // 2. Both protocols, every kind.
  SharedProgress progress("held-out visemes (" + r.look + ")",
                          static_cast<std::int64_t>(2 * variants.size() * visemes.size()), r.quiet);
  const FitTable known = FitKnownPose(r, shape, camera.P, visemes, progress);
  const FitTable estimated = FitEstimatedPose(r, visemes, calibration, progress);
  progress.Finish();

  // 3. Evaluated by tracker/eval, summarised.
  Json out = {{"visemes", names}, {"camera_rms_px", camera.rms_px}};
  for (const auto& [name, fits] :
       {std::pair{"known_pose", &known}, {"estimated_pose", &estimated}}) {
    const Json evaluation =
        EvaluateProtocol(r, parameters, *fits, r.out / "truth.tsv", r.out / name);
    if (!out.contains("neutral")) {
      out["neutral"] = {{"rms_mm", evaluation.at("neutral").at("rms_mm")},
                        {"values", evaluation.at("neutral").at("per_frame").at("rms_mm")}};
      out["modelling"] = {{"rms_mm", evaluation.at("modelling").at("rms_mm")},
                          {"values", evaluation.at("modelling").at("values")}};
    }
    Json summary = SummariseVisemeEvaluation(evaluation, names, kinds);
    out["modelling_mean_mm"] = summary["modelling_mean_mm"];
    out[name] = {{"evaluation", RelativeTo(r.out / name / "eval" / "evaluation.html", r.root)},
                 {"tracks", summary["tracks"]}};
  }
  return out;
}

}  // namespace plavis::study
