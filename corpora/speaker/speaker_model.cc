#include "corpora/speaker/speaker_model.h"

#include <unistd.h>

#include <cstdio>
#include <system_error>

#include "core/error.h"
#include "corpora/speaker/recording_session.h"
#include "tracker/build/model_builder.h"

namespace plavis::speaker {
namespace {

namespace fs = std::filesystem;

/// A fresh folder under /tmp, removed with everything in it when the object goes.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    char pattern[] = "/tmp/plavis-session-XXXXXX";
    if (!mkdtemp(pattern)) throw core::Error("cannot create a temporary folder in /tmp");
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

SpeakerModel BuildDefaultModel(bool quiet) {
  const TemporaryFolder tmp;
  if (!quiet) std::fprintf(stderr, "no --model: building the virtual speaker's default model\n");
  const VirtualSpeaker person;
  StudioOptions studio;
  studio.tracking = false;  // the model needs the four views only
  RecordSession(person, studio, tmp.path() / "session", true);
  tracker::BuildOptions options;
  options.quiet = true;
  tracker::BuildResult result =
      tracker::BuildModel(tracker::ReadSession(tmp.path() / "session"), options);
  SpeakerModel m;
  auto model = std::make_shared<tracker::ShapeModel>(result.pca.model);
  m.mesh = tracker::BuildFaceMesh(*model);
  m.model = std::move(model);
  return m;
}

}  // namespace

SpeakerModel LoadOrBuildSpeakerModel(const fs::path& dir, bool quiet) {
  if (dir.empty()) return BuildDefaultModel(quiet);
  SpeakerModel m;
  auto model = std::make_shared<tracker::ShapeModel>(tracker::LoadShapeModel(dir));
  m.mesh = tracker::LoadFaceMesh(dir, *model);
  m.model = std::move(model);
  return m;
}

}  // namespace plavis::speaker
