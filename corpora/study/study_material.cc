#include "corpora/study/study_material.h"

#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "corpora/speaker/recording_session.h"
#include "corpora/speaker/virtual_speaker.h"
#include "corpora/study/study_paths.h"
#include "tracker/appearance/appearance_builder.h"
#include "tracker/build/model_builder.h"

namespace plavis::study {
namespace fs = std::filesystem;

bool HasAppearanceModel(const fs::path& model, const std::string& look,
                        tracker::AppearanceKind kind) {
  std::error_code ec;
  const fs::path dir = model / "appearance" / look;
  return fs::exists(dir / "training.tsv", ec) &&
         fs::exists(dir / tracker::AppearanceKindName(kind) / "appearance.json", ec);
}

namespace {

void CheckGivenFolders(const StudyOptions& o) {
  std::error_code ec;
  if (!fs::exists(o.model / "model.json", ec)) {
    throw core::InputError("--model " + o.model.string() +
                           ": not a model folder (no model.json; made by plavis model build)");
  }
  if (!fs::exists(o.session / "session.json", ec)) {
    throw core::InputError("--session " + o.session.string() +
                           ": not a session folder (no session.json; made by plavis speaker "
                           "synth)");
  }
  for (const std::string& look : o.looks) {
    if (!fs::exists(o.session / "tracking" / look / "visemes.tsv", ec)) {
      throw core::InputError("--session " + o.session.string() + ": no tracking/" + look +
                             "/visemes.tsv (the visemes filmed by the tracking camera; plavis "
                             "speaker synth without --no-tracking)");
    }
  }
}

/// Builds the kinds of each look that the model lacks.
void BuildMissingAppearance(const StudyOptions& o, StudyMaterial& m) {
  for (const std::string& look : o.looks) {
    tracker::AppearanceBuildOptions build;
    build.look = look;
    build.kinds.clear();
    for (const auto kind : o.kinds)
      if (!HasAppearanceModel(m.model, look, kind)) build.kinds.push_back(kind);
    if (build.kinds.empty()) continue;
    build.quiet = o.quiet;
    if (!o.quiet)
      std::fprintf(stderr, "study: building the appearance models of %s\n", look.c_str());
    tracker::BuildAppearanceModels(m.session, m.model, build);
    for (const auto kind : build.kinds)
      m.appearance_built.push_back(look + "/" + tracker::AppearanceKindName(kind));
  }
}

}  // namespace

StudyMaterial PrepareMaterial(const StudyOptions& o, const fs::path& folder) {
  const auto start = std::chrono::steady_clock::now();
  StudyMaterial m;
  if (!o.model.empty()) {
    CheckGivenFolders(o);
    m.session = o.session;
    m.model = o.model;
  } else {
    m.session = folder / "session";
    m.model = folder / "model";
    if (!o.quiet)
      std::fprintf(stderr, "study: filming the default session of the virtual studio\n");
    speaker::RecordSession(speaker::VirtualSpeaker(), speaker::StudioOptions(), m.session, o.quiet);
    m.session_built = true;
    if (!o.quiet) std::fprintf(stderr, "study: building the shape model\n");
    tracker::BuildOptions build;
    build.quiet = true;
    const tracker::SessionData session = tracker::ReadSession(m.session);
    tracker::WriteModelFolder(tracker::BuildModel(session, build), session, m.model);
    m.model_built = true;
  }
  BuildMissingAppearance(o, m);
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

core::Json MaterialJson(const StudyMaterial& m, const fs::path& root) {
  return {{"session", RelativeTo(m.session, root)}, {"model", RelativeTo(m.model, root)},
          {"session_built", m.session_built},       {"model_built", m.model_built},
          {"appearance_built", m.appearance_built}, {"seconds", m.seconds}};
}

}  // namespace plavis::study
