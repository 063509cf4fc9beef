#pragma once
// What the study tracks with and on: a session of the virtual studio (its visemes filmed by the
// tracking camera in both looks), the shape model built from it, and the appearance models of
// every studied look and kind (thesis chapters 1-2). Either given, or made in the study folder.

#include <filesystem>
#include <string>
#include <vector>

#include "core/json.h"
#include "corpora/study/study_options.h"

namespace plavis::study {

struct StudyMaterial {
  std::filesystem::path session, model;
  bool session_built = false;  ///< filmed by the study (the virtual studio's defaults)
  bool model_built = false;    ///< built by the study from that session
  /// "look/kind" of every appearance model the study built (missing before).
  std::vector<std::string> appearance_built;
  double seconds = 0;
};

/// True when MODEL/appearance/<look>/ has training.tsv and the folder of `kind`.
bool HasAppearanceModel(const std::filesystem::path& model, const std::string& look,
                        tracker::AppearanceKind kind);

/// With options.session and options.model: checks that they are folders of the right kind and
/// builds the appearance models of a studied look and kind that MODEL lacks (into MODEL, as
/// `plavis appearance build SESSION --model MODEL --look L --kinds ...` would). Without them:
/// films the default session into `folder`/session (`plavis speaker synth`), builds the model
/// into `folder`/model (`plavis model build`) and the appearance models of every studied look.
/// Progress on stderr unless options.quiet. Throws core::InputError naming the folder at
/// fault (no model.json, no tracking/<look>/ in the session).
StudyMaterial PrepareMaterial(const StudyOptions& options, const std::filesystem::path& folder);

/// {"session", "model", "session_built", "model_built", "appearance_built", "seconds"}; paths
/// inside `root` are written relative to it.
core::Json MaterialJson(const StudyMaterial& material, const std::filesystem::path& root);

}  // namespace plavis::study
