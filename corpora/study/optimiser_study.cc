#include "corpora/study/optimiser_study.h"

#include <chrono>
#include <cstdio>
#include <thread>

#include "core/atomic_output.h"
#include "core/text.h"
#include "corpora/study/held_out_visemes.h"
#include "corpora/study/sentence_summary.h"
#include "corpora/study/sentence_takes.h"
#include "corpora/study/study_material.h"
#include "corpora/study/study_parallel.h"
#include "corpora/study/track_variant.h"
#include "corpora/study/tracking_study.h"

namespace plavis::study {
namespace fs = std::filesystem;
using Json = core::Json;

namespace {

using Clock = StudyClock;

Json SettingsJson(const StudyOptions& o) {
  Json kinds = Json::array(), optimisers = Json::array();
  for (const auto k : o.kinds) kinds.push_back(tracker::AppearanceKindName(k));
  for (const auto m : StudiedOptimisers()) optimisers.push_back(tracker::OptimiserName(m));
  return {{"looks", o.looks},
          {"kinds", kinds},
          {"optimisers", optimisers},
          {"sentences", o.sentences},
          {"threads", o.threads},
          {"quick", o.quick},
          {"tracks", VariantNames(TrackVariants(o.kinds, StudiedOptimisers()))}};
}

/// The tracking study's phases 2 and 3 with both optimisers, per look.
void TrackEveryLook(const StudyOptions& o, const StudyMaterial& material, const fs::path& root,
                    Json& study, Json& seconds) {
  const std::vector<tracker::Optimiser> optimisers = StudiedOptimisers();
  const std::vector<std::string> names = VariantNames(TrackVariants(o.kinds, optimisers));
  auto t = Clock::now();
  study["visemes"] = Json::object();
  for (const std::string& look : o.looks) {
    VisemeStudyRequest v{material, look,      o.kinds, root / "visemes" / look,
                         root,     o.threads, o.quiet};
    v.optimisers = optimisers;
    v.search = o.search;
    study["visemes"][look] = StudyHeldOutVisemes(v);
  }
  seconds["visemes"] = Since(t);
  t = Clock::now();
  std::vector<int> ids;
  for (int id = 1; id <= o.sentences; ++id) ids.push_back(id);
  study["sentences"] = Json::object();
  for (const std::string& look : o.looks) {
    if (!o.quiet)
      std::fprintf(stderr, "optimisers: %zu sentences in the %s look\n", ids.size(), look.c_str());
    SentenceStudyRequest s{material, look,      o.kinds, ids, root / "sentences" / look,
                           root,     o.threads, o.quiet};
    s.optimisers = optimisers;
    s.search = o.search;
    study["sentences"][look] = SummariseSentences(RunSentences(s), names, root);
  }
  seconds["sentences"] = Since(t);
}

}  // namespace

StudyOptions OptimiserStudyOptions::AsStudyOptions() const {
  StudyOptions o;
  o.out = out;
  o.session = session;
  o.model = model;
  o.looks = looks;
  o.kinds = kinds;
  o.sentences = sentences;
  o.threads = threads;
  o.quick = quick;
  o.quiet = quiet;
  o.search = search;
  return o;
}

std::vector<tracker::Optimiser> StudiedOptimisers() {
  return {tracker::Optimiser::kNelderMead, tracker::Optimiser::kLevenbergMarquardt};
}

Json RunOptimiserStudy(const OptimiserStudyOptions& options) {
  const StudyOptions o = options.AsStudyOptions().Effective();
  o.Check();
  core::PrepareOutputParent(o.out);
  const auto start = Clock::now();
  Json study;
  study["format"] = "plavis-optimiser-study-1";
  study["settings"] = SettingsJson(o);
  study["machine"] = MachineJson();
  core::AtomicDirectory out(o.out);
  const fs::path& root = out.staging();

  // 1. The material (as the tracking study's), 2-3. visemes and sentences, both optimisers.
  const StudyMaterial material = PrepareMaterial(o, root);
  study["material"] = MaterialJson(material, root);
  Json seconds = {{"material", material.seconds}};
  TrackEveryLook(o, material, root, study, seconds);

  // 4. The comparison, its table and figure.
  study["comparison"] = CompareOptimisers(study);
  study["machine"]["load_average_end"] = LoadAverage();
  seconds["total"] = Since(start);
  study["seconds"] = seconds;
  core::WriteFileAtomically(root / "optimisers.json", study.dump(2) + "\n");
  core::WriteFileAtomically(root / "optimisers.tsv", OptimiserTable(study["comparison"]));
  core::WriteFileAtomically(root / "optimisers.svg", OptimiserFigure(study["comparison"]));
  out.Commit();
  if (!o.quiet)
    std::fprintf(stderr, "optimisers: wrote %s/optimisers.{json,tsv,svg} in %.0f s\n",
                 o.out.c_str(), seconds["total"].get<double>());
  return study;
}

}  // namespace plavis::study
