// The model the virtual speaker's recordings use (corpora/speaker/speaker_model.h) and
// `plavis speaker record` as a library call (speaker::RecordTake). The default model is
// compared with the one `plavis speaker synth` + `plavis model build` make from the command line.

#include "corpora/speaker/speaker_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "corpora/speaker/speaker_take.h"
#include "tests/test_util.h"

namespace plavis::speaker {
namespace {

namespace fs = std::filesystem;

class SpeakerModelFolder : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const auto synth = testing::RunPlavis("speaker synth --no-tracking --quiet --out '" +
                                          (dir_->path() / "session").string() + "'");
    ASSERT_EQ(synth.exit_code, 0) << synth.err;
    const auto build = testing::RunPlavis("model build '" + (dir_->path() / "session").string() +
                                          "' --quiet --out '" + Model().string() + "'");
    ASSERT_EQ(build.exit_code, 0) << build.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Model() { return dir_->path() / "model"; }
  static testing::TempDir* dir_;
};
testing::TempDir* SpeakerModelFolder::dir_ = nullptr;

TEST_F(SpeakerModelFolder, DefaultModelIsTheOneTheCommandsBuild) {
  const SpeakerModel built = LoadOrBuildSpeakerModel("", true);
  const SpeakerModel loaded = LoadOrBuildSpeakerModel(Model(), true);
  ASSERT_TRUE(built.model && loaded.model);
  EXPECT_EQ(built.model->parameter_names(), loaded.model->parameter_names());
  ASSERT_EQ(built.model->point_count(), loaded.model->point_count());
  // The folder holds the model as text: equal to its printed precision (mm).
  EXPECT_TRUE(testing::MatrixNear(built.model->mean(), loaded.model->mean(), 1e-6));
  EXPECT_TRUE(testing::MatrixNear(built.model->modes(), loaded.model->modes(), 1e-6));
  EXPECT_EQ(built.mesh.triangles, loaded.mesh.triangles);
  EXPECT_GT(built.mesh.triangles.size(), 100u);
}

TEST_F(SpeakerModelFolder, MissingFolderIsNamed) {
  const fs::path missing = dir_->path() / "no-model";
  try {
    LoadOrBuildSpeakerModel(missing, true);
    ADD_FAILURE() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
}

TEST_F(SpeakerModelFolder, RecordTakeResolvesTheSentenceNumber) {
  // Sentence 3 of the thesis's appendix: "Elle m'étripa."
  TakeOptions take;
  take.sentence = 3;
  take.video = false;
  const fs::path out = dir_->path() / "take";
  const RecordedTake r = RecordTake(take, RecordingOptions(), Model(), out, true);
  EXPECT_EQ(r.take.token, "Elle m'étripa.");
  std::ifstream in(out / "take.json");
  const nlohmann::json meta = nlohmann::json::parse(in);
  EXPECT_EQ(meta["token"], "Elle m'étripa.");
  EXPECT_EQ(meta["sentence"], 3);
  EXPECT_FALSE(fs::exists(out / "natural.mp4"));
  EXPECT_EQ(r.summary.frames, meta["frames"].get<int>());
}

TEST_F(SpeakerModelFolder, RecordTakeChecksItsOptionsBeforeTheModel) {
  // With a model folder that does not exist, the options' errors come first: they are checked
  // before anything is loaded, built or written.
  const fs::path out = dir_->path() / "bad";
  const fs::path missing = dir_->path() / "no-model";
  TakeOptions take;
  take.sentence = 78;
  EXPECT_THROW(
      {
        try {
          RecordTake(take, RecordingOptions(), missing, out, true);
        } catch (const core::InputError& e) {
          EXPECT_NE(std::string(e.what()).find("--sentence"), std::string::npos) << e.what();
          throw;
        }
      },
      core::InputError);
  RecordingOptions recording;
  recording.head_motion.rotation_deg = 30;
  EXPECT_THROW(
      {
        try {
          RecordTake(TakeOptions(), recording, missing, out, true);
        } catch (const core::InputError& e) {
          EXPECT_NE(std::string(e.what()).find("--head-motion-deg"), std::string::npos) << e.what();
          throw;
        }
      },
      core::InputError);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace plavis::speaker
