#include "corpora/study/robustness.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"
#include "corpora/speaker/sentences.h"
#include "corpora/speaker/speaker_take.h"
#include "corpora/study/robustness_report.h"
#include "corpora/study/sentence_summary.h"
#include "corpora/study/sentence_takes.h"
#include "corpora/study/study_material.h"
#include "corpora/study/study_parallel.h"
#include "corpora/study/study_paths.h"
#include "tracker/eval/evaluation.h"
#include "tracker/eval/posture_error.h"
#include "tracker/track/track_video.h"

namespace plavis::study {
namespace fs = std::filesystem;
using Json = core::Json;

namespace {

using Clock = StudyClock;

/// One take: a sentence of a look with one level of head motion.
struct TakeJob {
  std::string look;
  int sentence = 0;
  double head_motion_mm = 0;
  fs::path folder;
  double t0_s = 0;
  int frames = 0;
  double seconds = 0;
};

/// One track of a take: the reference (unperturbed; the reference of every factor on a take of
/// the head at rest, the head-motion level of its take otherwise), or a level of noise or gain.
struct TrackJob {
  std::size_t take = 0;
  bool reference = true;
  RobustnessFactor factor = RobustnessFactor::kNoise;  ///< when not the reference
  double level = 0;
  tracker::AppearanceKind kind = tracker::AppearanceKind::kTexLin;
  fs::path file;
  // Results, per frame: 3D RMS (mm), head-pose errors, evaluations.
  std::vector<double> rms, translation_mm, rotation_deg;
  std::vector<int> evaluations;
  int frames_at_budget = 0;
  double seconds = 0;
};

TrackJob Job(std::size_t take, bool reference, RobustnessFactor factor, double level,
             tracker::AppearanceKind kind, fs::path file) {
  TrackJob j;
  j.take = take;
  j.reference = reference;
  j.factor = factor;
  j.level = level;
  j.kind = kind;
  j.file = std::move(file);
  return j;
}

/// The number of a level in a file name ("0.6", "16").
std::string LevelName(double v) { return core::Format("%g", v); }

void CheckModel(const RobustnessOptions& o) {
  std::error_code ec;
  if (!fs::exists(o.model / "model.json", ec)) {
    throw core::InputError("--model " + o.model.string() +
                           ": not a model folder (no model.json; made by plavis model build)");
  }
  for (const std::string& look : o.looks) {
    for (const auto kind : o.kinds) {
      const std::string k = tracker::AppearanceKindName(kind);
      if (HasAppearanceModel(o.model, look, kind)) continue;
      throw core::InputError("--model " + o.model.string() + ": no appearance model " + look + "/" +
                             k + " (made by plavis appearance build SESSION --model " +
                             o.model.string() + " --look " + look + " --kinds " + k + ")");
    }
  }
}

std::vector<TakeJob> PlanTakes(const RobustnessOptions& o, const fs::path& root) {
  std::vector<TakeJob> takes;
  for (const std::string& look : o.looks)
    for (int id = 1; id <= o.sentences; ++id)
      for (const double mm : o.head_motion_mm)
        takes.push_back(
            {look, id, mm,
             root / "takes" / look / core::Format("%02d-head%s", id, LevelName(mm).c_str())});
  return takes;
}

/// Records every take (in parallel): one source per look and level of head motion, each with
/// its own renderer per worker thread.
void RecordTakes(const RobustnessOptions& o, std::vector<TakeJob>& takes) {
  std::map<std::pair<std::string, double>, std::unique_ptr<speaker::VirtualRecordings>> sources;
  for (const TakeJob& t : takes) {
    auto& source = sources[{t.look, t.head_motion_mm}];
    if (source) continue;
    speaker::HeadMotionOptions motion;
    motion.translation_mm = t.head_motion_mm;
    motion.rotation_deg = t.head_motion_mm * o.head_motion_deg_per_mm;
    motion.Check();
    source = MakeLookRecordings(o.model, t.look, motion);
  }
  SharedProgress progress("robustness: recording", static_cast<std::int64_t>(takes.size()),
                          o.quiet);
  ParallelFor(
      static_cast<int>(takes.size()), o.threads,
      [&](int i) {
        TakeJob& t = takes[static_cast<std::size_t>(i)];
        speaker::TakeOptions take;
        take.sentence = t.sentence;
        take.token = speaker::ThesisSentence(t.sentence, "--sentences").text;
        const speaker::TakeSummary s =
            speaker::WriteTake(*sources.at({t.look, t.head_motion_mm}), take, t.folder, true);
        t.frames = s.frames;
        t.seconds = s.seconds;
        t.t0_s = ReadTakeStart(t.folder / "take.json");
        progress.Step();
      },
      [&] {
        for (auto& [key, source] : sources) source->ReleaseThread();
      });
  progress.Finish();
}

/// Every track of every take; the texture models (the slowest) first, so that the threads end
/// together.
std::vector<TrackJob> PlanTracks(const RobustnessOptions& o, const std::vector<TakeJob>& takes) {
  std::vector<TrackJob> jobs;
  for (const auto kind : o.kinds) {
    const std::string k = tracker::AppearanceKindName(kind);
    for (std::size_t t = 0; t < takes.size(); ++t) {
      const fs::path& dir = takes[t].folder;
      jobs.push_back(Job(t, true, RobustnessFactor::kHeadMotion, takes[t].head_motion_mm, kind,
                         dir / (k + ".tsv")));
      if (takes[t].head_motion_mm != ReferenceLevel(RobustnessFactor::kHeadMotion)) continue;
      for (const double s : o.noise_sigmas)
        if (s != ReferenceLevel(RobustnessFactor::kNoise))
          jobs.push_back(Job(t, false, RobustnessFactor::kNoise, s, kind,
                             dir / (k + "-noise" + LevelName(s) + ".tsv")));
      for (const double g : o.gains)
        if (g != ReferenceLevel(RobustnessFactor::kGain))
          jobs.push_back(Job(t, false, RobustnessFactor::kGain, g, kind,
                             dir / (k + "-gain" + LevelName(g) + ".tsv")));
    }
  }
  std::stable_partition(jobs.begin(), jobs.end(),
                        [](const TrackJob& j) { return tracker::IsTextureKind(j.kind); });
  return jobs;
}

/// Tracks one take with one perturbation, writes the trajectory and measures it against the
/// take's ground truth.
void RunTrack(const RobustnessOptions& o, const tracker::ShapeModel& shape, const TakeJob& take,
              TrackJob& job) {
  tracker::TrackOptions t;
  t.kind = job.kind;
  t.look = take.look;
  t.search = o.search;
  t.normalisation = o.texture_normalisation;
  t.start_time_s = take.t0_s;
  t.quiet = true;
  t.perturbation.seed = o.seed;
  if (!job.reference && job.factor == RobustnessFactor::kNoise)
    t.perturbation.noise_sigma = job.level;
  if (!job.reference && job.factor == RobustnessFactor::kGain) t.perturbation.gain = job.level;
  const tracker::TrackResult r =
      tracker::TrackVideo(take.folder / "natural.mp4", o.model, take.folder / "calibration", t);
  tracker::WriteTrajectory(r.trajectory, job.file);
  const tracker::Trajectory truth =
      tracker::ReadTrajectory(take.folder / "ground_truth.tsv", shape.parameter_names());
  if (truth.frames.size() != r.trajectory.frames.size()) {
    throw core::InputError(core::Format("%s: %zu frames tracked, but the ground truth has %zu",
                                        job.file.c_str(), r.trajectory.frames.size(),
                                        truth.frames.size()));
  }
  for (std::size_t f = 0; f < truth.frames.size(); ++f) {
    const tracker::TrajectoryFrame& a = r.trajectory.frames[f];
    const tracker::TrajectoryFrame& b = truth.frames[f];
    job.rms.push_back(tracker::PostureRms(shape, a.alpha, b.alpha));
    const tracker::PoseError e = tracker::ComparePoses(a.pose, b.pose);
    job.translation_mm.push_back(e.translation_mm);
    job.rotation_deg.push_back(e.rotation_deg);
  }
  job.evaluations = r.evaluations;
  job.frames_at_budget = r.frames_at_budget;
  job.seconds = r.seconds;
}

void RunTracks(const RobustnessOptions& o, const std::vector<TakeJob>& takes,
               std::vector<TrackJob>& jobs) {
  const tracker::ShapeModel shape = tracker::LoadShapeModel(o.model);
  SharedProgress progress("robustness: tracking", static_cast<std::int64_t>(jobs.size()), o.quiet);
  ParallelFor(static_cast<int>(jobs.size()), o.threads, [&](int i) {
    TrackJob& job = jobs[static_cast<std::size_t>(i)];
    RunTrack(o, shape, takes[job.take], job);
    progress.Step();
  });
  progress.Finish();
}

/// Whether `job` is a track of the curve of `factor` at `level` in `look` with `kind`.
bool OnCurve(const TrackJob& job, const TakeJob& take, RobustnessFactor factor, double level) {
  if (factor == RobustnessFactor::kHeadMotion) return job.reference && take.head_motion_mm == level;
  const bool at_rest = take.head_motion_mm == ReferenceLevel(RobustnessFactor::kHeadMotion);
  if (!at_rest) return false;
  if (level == ReferenceLevel(factor)) return job.reference;
  return !job.reference && job.factor == factor && job.level == level;
}

/// One point of a curve: the frames of its tracks (one per sentence) pooled.
Json CurvePoint(double level, const std::vector<const TrackJob*>& tracks,
                const std::vector<TakeJob>& takes, const fs::path& root) {
  std::vector<double> rms, translation, rotation, evals;
  Json sentences = Json::array(), files = Json::array();
  int at_budget = 0;
  double seconds = 0;
  for (const TrackJob* j : tracks) {
    rms.insert(rms.end(), j->rms.begin(), j->rms.end());
    translation.insert(translation.end(), j->translation_mm.begin(), j->translation_mm.end());
    rotation.insert(rotation.end(), j->rotation_deg.begin(), j->rotation_deg.end());
    evals.insert(evals.end(), j->evaluations.begin(), j->evaluations.end());
    at_budget += j->frames_at_budget;
    seconds += j->seconds;
    files.push_back(RelativeTo(j->file, root));
    sentences.push_back({{"sentence", takes[j->take].sentence},
                         {"track", RelativeTo(j->file, root)},
                         {"rms_median_mm", tracker::SummaryStats(j->rms)["median"]}});
  }
  const auto above =
      std::count_if(rms.begin(), rms.end(), [](double v) { return v > kLostTrackMm; });
  const Json e = tracker::SummaryStats(evals);
  return {{"level", level},
          {"frames", rms.size()},
          {"rms_mm", tracker::SummaryStats(rms)},
          {"frames_above_3mm", above},
          {"translation_error_mm", tracker::SummaryStats(translation)},
          {"rotation_error_deg", tracker::SummaryStats(rotation)},
          {"evals_per_frame", {{"mean", e["mean"]}, {"median", e["median"]}}},
          {"frames_at_budget", at_budget},
          {"seconds", seconds},
          {"sentences", sentences}};
}

Json LookCurves(const RobustnessOptions& o, const std::string& look,
                const std::vector<TakeJob>& takes, const std::vector<TrackJob>& jobs,
                const fs::path& root) {
  Json factors = Json::object();
  for (const RobustnessFactor factor : kRobustnessFactors) {
    Json curves = Json::object();
    for (const auto kind : o.kinds) {
      Json points = Json::array(), median = Json::array(), p90 = Json::array();
      for (const double level : o.Levels(factor)) {
        std::vector<const TrackJob*> on;
        for (const TrackJob& j : jobs)
          if (j.kind == kind && takes[j.take].look == look &&
              OnCurve(j, takes[j.take], factor, level))
            on.push_back(&j);
        Json point = CurvePoint(level, on, takes, root);
        median.push_back(point["rms_mm"]["median"]);
        p90.push_back(point["rms_mm"]["p90"]);
        points.push_back(std::move(point));
      }
      curves[tracker::AppearanceKindName(kind)] = {
          {"median_mm", median}, {"p90_mm", p90}, {"points", points}};
    }
    factors[RobustnessFactorKey(factor)] = {{"levels", o.Levels(factor)}, {"kinds", curves}};
  }
  Json take_rows = Json::array();
  for (const TakeJob& t : takes) {
    if (t.look != look) continue;
    take_rows.push_back({{"sentence", t.sentence},
                         {"head_motion_mm", t.head_motion_mm},
                         {"head_motion_deg", t.head_motion_mm * o.head_motion_deg_per_mm},
                         {"folder", RelativeTo(t.folder, root)},
                         {"frames", t.frames},
                         {"t0_s", t.t0_s}});
  }
  return {{"takes", take_rows}, {"factors", factors}};
}

Json SettingsJson(const RobustnessOptions& o) {
  Json kinds = Json::array();
  for (const auto k : o.kinds) kinds.push_back(tracker::AppearanceKindName(k));
  return {{"model", o.model.string()},
          {"looks", o.looks},
          {"kinds", kinds},
          {"sentences", o.sentences},
          {"noise_sigma", o.noise_sigmas},
          {"gain", o.gains},
          {"head_motion_mm", o.head_motion_mm},
          {"head_motion_deg_per_mm", o.head_motion_deg_per_mm},
          {"seed", o.seed},
          {"texture_normalisation", tracker::TextureNormalisationName(o.texture_normalisation)},
          {"threads", o.threads},
          {"quick", o.quick}};
}

}  // namespace

Json RunRobustness(const RobustnessOptions& options) {
  options.Check();
  const RobustnessOptions o = options.Effective();
  CheckModel(o);
  core::PrepareOutputParent(o.out);
  const auto start = Clock::now();
  Json doc;
  doc["format"] = "plavis-tracking-robustness-1";
  doc["settings"] = SettingsJson(o);
  doc["machine"] = MachineJson();
  core::AtomicDirectory out(o.out);
  const fs::path& root = out.staging();

  // 1. The takes: every sentence of every look, at every level of head motion.
  std::vector<TakeJob> takes = PlanTakes(o, root);
  if (!o.quiet) std::fprintf(stderr, "robustness: recording %zu takes\n", takes.size());
  RecordTakes(o, takes);
  Json seconds = {{"recording", Since(start)}};

  // 2. The tracks: each kind on each take, the takes of the head at rest at every level of
  // noise and gain.
  auto t = Clock::now();
  std::vector<TrackJob> jobs = PlanTracks(o, takes);
  if (!o.quiet) std::fprintf(stderr, "robustness: %zu tracks\n", jobs.size());
  RunTracks(o, takes, jobs);
  seconds["tracking"] = Since(t);

  // 3. The curves, the table and the page.
  doc["looks"] = Json::object();
  for (const std::string& look : o.looks)
    doc["looks"][look] = LookCurves(o, look, takes, jobs, root);
  doc["machine"]["load_average_end"] = LoadAverage();
  seconds["total"] = Since(start);
  doc["seconds"] = seconds;
  WriteRobustnessReport(root, doc);
  out.Commit();
  if (!o.quiet)
    std::fprintf(stderr, "robustness: wrote %s/index.html in %.0f s\n", o.out.c_str(),
                 seconds["total"].get<double>());
  return doc;
}

}  // namespace plavis::study
