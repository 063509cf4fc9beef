// `plavis tracking study` end to end on the embedded virtual speaker (--quick: two sentences,
// the beads look, the four appearance models), its numbers checked independently: the 3D RMS
// errors recomputed here from the written trajectories and the model's own files (X = X0 + M α
// from mean.tsv and modes.tsv), the acoustic centres counted from the takes' TextGrids.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/json.h"
#include "tests/study/study_test_util.h"
#include "tests/test_util.h"

namespace plavis::study {
namespace {

using plavis::testing::kRecomputedFromFiles;

namespace fs = std::filesystem;
using Json = core::Json;
using testing::RunPlavis;
using testing::TempDir;

/// Phones of the TextGrid's "phones" tier that are not silences (the acoustic centres).
int CountPhones(const fs::path& textgrid) {
  std::ifstream in(textgrid);
  std::string line;
  bool phones = false;
  int count = 0;
  while (std::getline(in, line)) {
    if (line.find("name = ") != std::string::npos)
      phones = line.find("\"phones\"") != std::string::npos;
    const auto at = line.find("text = \"");
    if (!phones || at == std::string::npos) continue;
    const std::string text = line.substr(at + 8, line.rfind('"') - at - 8);
    if (!text.empty() && text != "_" && text != "#" && text != "sil" && text != "sp" &&
        text != "pau")
      ++count;
  }
  return count;
}

const char* kKinds[4] = {"tex_lin", "tex_cst", "la_lin", "la_cst"};

TEST(TrackingStudy, QuickStudyOfTheVirtualSpeaker) {
  TempDir tmp;
  const fs::path dir = tmp / "study";
  const auto r = RunPlavis("tracking study --quick --quiet --json --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json printed = Json::parse(r.out);
  const Json study = Json::parse(std::ifstream(dir / "study.json"));
  EXPECT_EQ(printed, study);

  // Structure: --quick is 2 sentences of the beads look, the four models.
  EXPECT_EQ(study["format"], "plavis-tracking-study-1");
  EXPECT_EQ(study["settings"]["looks"], Json{"beads"});
  EXPECT_EQ(study["settings"]["sentences"], 2);
  EXPECT_EQ(study["material"]["model"], "model");
  EXPECT_TRUE(study["material"]["session_built"].get<bool>());
  EXPECT_FALSE(study["visemes"].contains("teleconference"));
  const Json& visemes = study["visemes"]["beads"];
  // 20 % of the 68 visemes held out (thesis 4.2.1): round(13.6) = 14.
  ASSERT_EQ(visemes["visemes"].size(), 14u);
  for (const char* protocol : {"known_pose", "estimated_pose"}) {
    EXPECT_TRUE(fs::exists(dir / visemes[protocol]["evaluation"].get<std::string>()));
    for (const char* kind : kKinds)
      EXPECT_EQ(visemes[protocol]["tracks"][kind]["values"].size(), 14u);
  }
  const Json& sentences = study["sentences"]["beads"];
  ASSERT_EQ(sentences["sentences"].size(), 2u);
  EXPECT_EQ(sentences["sentences"][0]["text"], "Ma chemise est roussie.");  // the appendix's 1st
  EXPECT_EQ(sentences["sentences"][1]["text"], "Tiens-toi assis.");
  for (const Json& row : sentences["sentences"]) {
    EXPECT_TRUE(fs::exists(dir / row["evaluation"].get<std::string>())) << row["evaluation"];
    EXPECT_TRUE(fs::exists(dir / row["folder"].get<std::string>() / "natural.mp4"));
  }
  for (const char* f : {"figures/visemes-beads.svg", "figures/sentences-centres-beads.svg",
                        "figures/lips-A-beads.svg", "study.html"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream html(dir / "study.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("href=\"sentences/beads/01/eval/evaluation.html\""), std::string::npos);
  EXPECT_NE(page.find("Beside the thesis"), std::string::npos);

  // The sentences' 3D RMS, recomputed from the written trajectories and the model's files.
  const Model model = ReadModel(dir / "model");
  ASSERT_EQ(model.parameters.size(), 7u);
  for (const char* kind : kKinds) {
    std::vector<double> pooled;
    for (int s = 0; s < 2; ++s) {
      const fs::path take = dir / sentences["sentences"][s]["folder"].get<std::string>();
      const std::vector<double> rms =
          PerFrameRms(model, take / "ground_truth.tsv", take / (std::string(kind) + ".tsv"));
      EXPECT_EQ(static_cast<int>(rms.size()), sentences["sentences"][s]["frames"].get<int>());
      EXPECT_NEAR(Median(rms),
                  sentences["sentences"][s]["tracks"][kind]["rms_median_mm"].get<double>(),
                  kRecomputedFromFiles)
          << kind << " sentence " << s + 1;
      pooled.insert(pooled.end(), rms.begin(), rms.end());
    }
    const Json& frames = sentences["tracks"][kind]["frames"]["rms_mm"];
    EXPECT_NEAR(Median(pooled), frames["median"].get<double>(), kRecomputedFromFiles) << kind;
    EXPECT_NEAR(*std::max_element(pooled.begin(), pooled.end()), frames["max"].get<double>(),
                kRecomputedFromFiles);
  }

  // The held-out visemes' 3D RMS against training.tsv's inverted α (pose known).
  const Table training = ReadTsv(dir / "model/appearance/beads/training.tsv");
  const Table fit = ReadTsv(dir / "visemes/beads/known_pose/tex_lin.tsv");
  std::size_t k = 0;
  for (std::size_t row = 0; row < training.at("split").size(); ++row) {
    if (training.at("split")[row] != "test") continue;
    EXPECT_EQ(training.at("viseme")[row], visemes["visemes"][k].get<std::string>());
    const double rms = Rms(model, Alpha(fit, model, k), Alpha(training, model, row));
    EXPECT_NEAR(rms, visemes["known_pose"]["tracks"]["tex_lin"]["values"][k].get<double>(),
                kRecomputedFromFiles);
    ++k;
  }
  EXPECT_EQ(k, 14u);

  // The acoustic centres: every labelled phone of the two takes.
  const int phones = CountPhones(dir / "sentences/beads/01/speech.TextGrid") +
                     CountPhones(dir / "sentences/beads/02/speech.TextGrid");
  EXPECT_GT(phones, 15);
  EXPECT_EQ(sentences["centres"]["samples"].get<int>(), phones);
  EXPECT_EQ(sentences["tracks"]["tex_lin"]["centres"]["samples"].get<int>(), phones);

  // Beside the thesis: the teleconference rows are not studied in --quick.
  bool found = false;
  for (const Json& row : study["thesis"]["rows"]) {
    if (row["id"] == "4.10") {
      found = true;
      EXPECT_EQ(row["verdict"], "not studied here");
    }
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(study["thesis"]["ranking"]["beads"].contains("sentences_centres"));
  // Fig. 4.4: every model does better than the neutral posture, the tracker's start.
  for (const char* kind : kKinds)
    EXPECT_LT(sentences["tracks"][kind]["centres"]["rms_mm"]["median"].get<double>(),
              sentences["neutral"]["centres"]["rms_mm"]["median"].get<double>())
        << kind;
}

TEST(TrackingStudy, RejectsBadInputNamingItAndWritesNothing) {
  TempDir tmp;
  const std::string out = " --out " + (tmp / "s").string();
  const struct {
    std::string args, message;
  } cases[] = {
      {"--model " + (tmp / "m").string(), "--model and --session"},
      {"--sentences 0", "--sentences: '0'"},
      {"--sentences 78", "from 1 to 77"},
      {"--looks beads,studio", "--looks: 'studio'"},
      {"--kinds tex_lin,tex", "--kinds"},
      {"--threads 0", "--threads"},
      {"--model " + (tmp / "m").string() + " --session " + (tmp / "x").string(),
       "not a model folder"},
  };
  for (const auto& c : cases) {
    const auto r = RunPlavis("tracking study" + out + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(tmp / "s")) << c.args;
  }
}

}  // namespace
}  // namespace plavis::study
