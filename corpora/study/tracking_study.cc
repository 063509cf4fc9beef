#include "corpora/study/tracking_study.h"

#include <chrono>
#include <cstdio>
#include <thread>

#include "core/atomic_output.h"
#include "corpora/study/held_out_visemes.h"
#include "corpora/study/sentence_summary.h"
#include "corpora/study/sentence_takes.h"
#include "corpora/study/study_material.h"
#include "corpora/study/study_parallel.h"
#include "corpora/study/study_paths.h"
#include "corpora/study/study_report.h"
#include "corpora/study/thesis_comparison.h"

namespace plavis::study {
namespace fs = std::filesystem;
using Json = core::Json;

namespace {

using Clock = StudyClock;

Json SearchJson(const tracker::SearchOptions& s) {
  return {{"prediction", tracker::PredictionName(s.prediction)},
          {"rigid_prefit", s.rigid_prefit},
          {"rigid_step_mm", s.rigid_step_mm},
          {"rigid_step_deg", s.rigid_step_deg},
          {"coarse_scales", s.coarse_scales},
          {"first_frame_restarts", s.first_frame_restarts},
          {"restarts", s.restarts},
          {"pose_prior",
           {{"weight", s.pose_prior.weight},
            {"scale_mm", s.pose_prior.scale_mm},
            {"scale_deg", s.pose_prior.scale_deg},
            {"time_constant_s", s.pose_prior.time_constant_s}}}};
}

Json SettingsJson(const StudyOptions& o) {
  Json kinds = Json::array();
  for (const auto k : o.kinds) kinds.push_back(tracker::AppearanceKindName(k));
  return {{"looks", o.looks},     {"kinds", kinds},   {"sentences", o.sentences},
          {"threads", o.threads}, {"quick", o.quick}, {"search", SearchJson(o.search)}};
}

}  // namespace

Json RunTrackingStudy(const StudyOptions& options) {
  const StudyOptions o = options.Effective();
  o.Check();
  core::PrepareOutputParent(o.out);
  const auto start = Clock::now();
  Json study;
  study["format"] = "plavis-tracking-study-1";
  study["settings"] = SettingsJson(o);
  study["machine"] = MachineJson();
  core::AtomicDirectory out(o.out);
  const fs::path& root = out.staging();

  // 1. The material: session, shape model, appearance models.
  const StudyMaterial material = PrepareMaterial(o, root);
  study["material"] = MaterialJson(material, root);
  Json seconds = {{"material", material.seconds}};

  // 2. Held-out visemes, per look.
  auto t = Clock::now();
  study["visemes"] = Json::object();
  for (const std::string& look : o.looks) {
    VisemeStudyRequest request{material, look,      o.kinds, root / "visemes" / look,
                               root,     o.threads, o.quiet};
    request.search = o.search;
    study["visemes"][look] = StudyHeldOutVisemes(request);
  }
  seconds["visemes"] = Since(t);

  // 3. Sentences, per look: recorded, tracked, evaluated, pooled.
  t = Clock::now();
  std::vector<int> ids;
  for (int id = 1; id <= o.sentences; ++id) ids.push_back(id);
  std::vector<std::string> kinds;
  for (const auto k : o.kinds) kinds.push_back(tracker::AppearanceKindName(k));
  study["sentences"] = Json::object();
  for (const std::string& look : o.looks) {
    if (!o.quiet)
      std::fprintf(stderr, "study: %zu sentences in the %s look\n", ids.size(), look.c_str());
    SentenceStudyRequest request{material, look,      o.kinds, ids, root / "sentences" / look,
                                 root,     o.threads, o.quiet};
    request.search = o.search;
    const std::vector<SentenceRun> runs = RunSentences(request);
    study["sentences"][look] = SummariseSentences(runs, kinds, root);
  }
  seconds["sentences"] = Since(t);

  // 4. Beside the thesis, and the page.
  study["thesis"] = CompareWithThesis(study);
  study["machine"]["load_average_end"] = LoadAverage();
  seconds["total"] = Since(start);
  study["seconds"] = seconds;
  WriteStudyReport(root, study);
  out.Commit();
  if (!o.quiet)
    std::fprintf(stderr, "study: wrote %s/study.html in %.0f s\n", o.out.c_str(),
                 seconds["total"].get<double>());
  return study;
}

}  // namespace plavis::study
