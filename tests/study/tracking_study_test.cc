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
#include "tests/test_util.h"

namespace plavis::study {
namespace {

namespace fs = std::filesystem;
using Json = core::Json;
using testing::RunPlavis;
using testing::TempDir;

/// A TSV file as header → column of strings (comment lines skipped).
using Table = std::map<std::string, std::vector<std::string>>;
Table ReadTsv(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::string line;
  std::vector<std::string> header;
  Table t;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, '\t');) fields.push_back(f);
    if (header.empty()) {
      header = fields;
      continue;
    }
    for (std::size_t i = 0; i < header.size(); ++i) t[header[i]].push_back(fields.at(i));
  }
  return t;
}

/// The shape model as its files give it: X0 (3N) and M (3N × parameters).
struct Model {
  std::vector<std::string> parameters;
  Eigen::VectorXd x0;
  Eigen::MatrixXd m;
};
Model ReadModel(const fs::path& dir) {
  const Table mean = ReadTsv(dir / "mean.tsv"), modes = ReadTsv(dir / "modes.tsv");
  Model model;
  for (const auto& [column, values] : modes)
    if (column != "coordinate") model.parameters.push_back(column);
  const std::size_t n = mean.at("name").size();
  model.x0.resize(3 * n);
  model.m.resize(3 * n, model.parameters.size());
  std::map<std::string, std::size_t> row;
  for (std::size_t r = 0; r < modes.at("coordinate").size(); ++r)
    row[modes.at("coordinate")[r]] = r;
  const char* axes[3] = {"x", "y", "z"};
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      model.x0[3 * i + a] = std::stod(mean.at(axes[a])[i]);
      const std::size_t r = row.at(mean.at("name")[i] + "." + axes[a]);
      for (std::size_t p = 0; p < model.parameters.size(); ++p)
        model.m(3 * i + a, p) = std::stod(modes.at(model.parameters[p])[r]);
    }
  }
  return model;
}

Eigen::VectorXd Alpha(const Table& t, const Model& model, std::size_t row) {
  Eigen::VectorXd a(model.parameters.size());
  for (std::size_t p = 0; p < model.parameters.size(); ++p)
    a[p] = std::stod(t.at(model.parameters[p])[row]);
  return a;
}

/// sqrt((1/N) Σ ‖X_i(a) − X_i(b)‖²), X = X0 + M α (the thesis's 3D RMS over all points).
double Rms(const Model& model, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd xa = model.x0 + model.m * a, xb = model.x0 + model.m * b;
  return std::sqrt((xa - xb).squaredNorm() / (model.x0.size() / 3));
}

std::vector<double> PerFrameRms(const Model& model, const fs::path& truth, const fs::path& track) {
  const Table t = ReadTsv(truth), k = ReadTsv(track);
  EXPECT_EQ(t.at("frame").size(), k.at("frame").size());
  std::vector<double> rms;
  for (std::size_t f = 0; f < t.at("frame").size(); ++f)
    rms.push_back(Rms(model, Alpha(k, model, f), Alpha(t, model, f)));
  return rms;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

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
                  sentences["sentences"][s]["tracks"][kind]["rms_median_mm"].get<double>(), 1e-9)
          << kind << " sentence " << s + 1;
      pooled.insert(pooled.end(), rms.begin(), rms.end());
    }
    const Json& frames = sentences["tracks"][kind]["frames"]["rms_mm"];
    EXPECT_NEAR(Median(pooled), frames["median"].get<double>(), 1e-9) << kind;
    EXPECT_NEAR(*std::max_element(pooled.begin(), pooled.end()), frames["max"].get<double>(), 1e-9);
  }

  // The held-out visemes' 3D RMS against training.tsv's inverted α (pose known).
  const Table training = ReadTsv(dir / "model/appearance/beads/training.tsv");
  const Table fit = ReadTsv(dir / "visemes/beads/known_pose/tex_lin.tsv");
  std::size_t k = 0;
  for (std::size_t row = 0; row < training.at("split").size(); ++row) {
    if (training.at("split")[row] != "test") continue;
    EXPECT_EQ(training.at("viseme")[row], visemes["visemes"][k].get<std::string>());
    const double rms = Rms(model, Alpha(fit, model, k), Alpha(training, model, row));
    EXPECT_NEAR(rms, visemes["known_pose"]["tracks"]["tex_lin"]["values"][k].get<double>(), 1e-9);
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
