#include "corpora/study/sentence_takes.h"

#include <memory>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"
#include "corpora/speaker/sentences.h"
#include "corpora/speaker/speaker_recordings.h"
#include "corpora/speaker/speaker_take.h"
#include "corpora/speaker/tracking_camera.h"
#include "corpora/study/study_parallel.h"
#include "corpora/study/study_paths.h"
#include "corpora/study/track_variant.h"
#include "tracker/eval/evaluate_files.h"
#include "tracker/eval/evaluation_report.h"
#include "tracker/model/face_mesh.h"
#include "tracker/track/track_video.h"

namespace plavis::study {
namespace fs = std::filesystem;

std::unique_ptr<speaker::VirtualRecordings> MakeLookRecordings(
    const fs::path& model_dir, const std::string& look,
    const speaker::HeadMotionOptions& head_motion) {
  auto model = std::make_shared<const tracker::ShapeModel>(tracker::LoadShapeModel(model_dir));
  tracker::FaceMesh mesh = tracker::LoadFaceMesh(model_dir, *model);
  speaker::RecordingOptions options;
  options.natural.look = speaker::ParseLook(look, "--looks");
  options.head_motion = head_motion;
  return std::make_unique<speaker::VirtualRecordings>(
      std::make_shared<const speaker::VirtualSpeaker>(), std::move(model), std::move(mesh),
      options);
}

double ReadTakeStart(const fs::path& take_json) {
  const core::Json j = core::ParseJson(core::ReadFile(take_json), take_json.string());
  if (!j.contains("t0_s") || !j["t0_s"].is_number())
    throw core::InputError(take_json.string() + ": no number 't0_s'");
  return j["t0_s"].get<double>();
}

namespace {

TrackRun Track(const SentenceStudyRequest& r, const SentenceRun& run, const TrackVariant& variant) {
  tracker::TrackOptions o;
  o.kind = variant.kind;
  o.method = variant.optimiser;
  o.look = r.look;
  o.search = r.search;
  o.start_time_s = run.t0_s;
  o.quiet = true;
  const tracker::TrackResult t = tracker::TrackVideo(run.folder / "natural.mp4", r.material.model,
                                                     run.folder / "calibration", o);
  const std::string& name = variant.name;
  tracker::WriteTrajectory(t.trajectory, run.folder / (name + ".tsv"));
  return {name,
          static_cast<int>(t.trajectory.frames.size()),
          t.seconds,
          t.evaluations,
          t.frames_at_budget,
          t.cost_median};
}

core::Json Evaluate(const SentenceStudyRequest& r, const SentenceRun& run) {
  tracker::EvaluateRequest e;
  e.truth = run.folder / "ground_truth.tsv";
  e.model = r.material.model;
  for (const TrackRun& t : run.tracks)
    e.tracks.emplace_back(t.kind, run.folder / (t.kind + ".tsv"));
  e.labels = run.folder / "speech.TextGrid";
  e.out = run.folder / "eval";
  core::Json evaluation = tracker::RunEvaluation(e);
  RelativisePaths(evaluation, r.root);
  tracker::WriteEvaluationFolder(e.out, evaluation);
  return evaluation;
}

}  // namespace

std::vector<SentenceRun> RunSentences(const SentenceStudyRequest& r) {
  const std::unique_ptr<speaker::VirtualRecordings> source =
      MakeLookRecordings(r.material.model, r.look);
  std::vector<SentenceRun> runs(r.sentences.size());
  const std::vector<TrackVariant> variants = TrackVariants(r.kinds, r.optimisers);
  SharedProgress progress("sentences (" + r.look + ")",
                          static_cast<std::int64_t>(r.sentences.size() * (1 + variants.size())),
                          r.quiet);
  fs::create_directories(r.out);
  ParallelFor(
      static_cast<int>(r.sentences.size()), r.threads,
      [&](int i) {
        SentenceRun& run = runs[static_cast<std::size_t>(i)];
        run.id = r.sentences[static_cast<std::size_t>(i)];
        run.text = speaker::ThesisSentence(run.id, "--sentences").text;
        run.folder = r.out / core::Format("%02d", run.id);
        speaker::TakeOptions take;
        take.token = run.text;
        take.sentence = run.id;
        const speaker::TakeSummary s = speaker::WriteTake(*source, take, run.folder, true);
        run.frames = s.frames;
        run.duration_s = s.duration_s;
        run.record_seconds = s.seconds;
        run.t0_s = ReadTakeStart(run.folder / "take.json");
        progress.Step();
        for (const TrackVariant& variant : variants) {
          run.tracks.push_back(Track(r, run, variant));
          progress.Step();
        }
        run.evaluation = Evaluate(r, run);
      },
      [&] { source->ReleaseThread(); });
  progress.Finish();
  return runs;
}

}  // namespace plavis::study
