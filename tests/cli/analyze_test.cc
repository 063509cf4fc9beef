// End-to-end tests of `plavis analyze`: the machine-readable contract of the issue, exit codes,
// messages, and that failures leave no half-written output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace plavis {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string Thesis(const std::string& condition) {
  return testing::TestData("thesis/thesis-table5.3-" + condition + ".tsv").string();
}

// Expected values: tests/r/measures.R (base R).
TEST(AnalyzeCounts, JsonContractOnThesisPlf) {
  const auto r = testing::RunPlavis("analyze counts '" + Thesis("plf") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* key : {"labels", "n", "identification_rate", "error_rate", "H_s", "H_r", "H_M",
                          "H_error", "I", "T", "error_dispersion", "similarity", "dissimilarity"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["labels"], json({"b", "m", "v", "d", "n", "l", "z", "Z", "g", "R"}));
  EXPECT_EQ(j["n"], 3060);
  EXPECT_NEAR(j["error_rate"].get<double>(), 0.329411764705882, 1e-14);
  EXPECT_NEAR(j["identification_rate"].get<double>(), 2052.0 / 3060, 1e-14);
  EXPECT_NEAR(j["H_s"].get<double>(), 3.32192809488736, 1e-13);
  EXPECT_NEAR(j["H_r"].get<double>(), 3.29854807928565, 1e-13);
  EXPECT_NEAR(j["H_M"].get<double>(), 4.91982181688272, 1e-13);
  EXPECT_NEAR(j["H_error"].get<double>(), 0.914324246431782, 1e-13);
  EXPECT_NEAR(j["I"].get<double>(), 1.7006543572903, 1e-12);
  EXPECT_NEAR(j["T"].get<double>(), 0.511947973801029, 1e-13);
  EXPECT_NEAR(j["error_dispersion"].get<double>(), 4.21379936105437, 1e-12);
  // Table 5.4, row z: 26 16 61 170 49 41 306 147 142 44 (labels order).
  EXPECT_EQ(j["similarity"][6], json({26, 16, 61, 170, 49, 41, 306, 147, 142, 44}));
  EXPECT_NEAR(j["dissimilarity"][6][7].get<double>(), 1 - 147.0 / 306, 1e-15);
}

TEST(AnalyzeCounts, RowsOrientationAndReadableOutput) {
  testing::TempDir dir;
  testing::WriteText(dir / "m.tsv", "stimulus\\response\tb\td\nb\t3\t1\nd\t1\t3\n");
  const auto r =
      testing::RunPlavis("analyze counts '" + (dir / "m.tsv").string() + "' --stimuli rows");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("error rate ε         0.2500"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("error dispersion d_s 1.0000"), std::string::npos) << r.out;
}

TEST(AnalyzeCounts, BadCellIsAClearError) {
  testing::TempDir dir;
  testing::WriteText(dir / "m.tsv", "x\tb\td\nb\t3\t1\nd\t1\tthree\n");
  const auto r = testing::RunPlavis("analyze counts '" + (dir / "m.tsv").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "plavis: error: " + (dir / "m.tsv").string() +
                       ":3: column 'd': expected a non-negative count, got 'three'\n");
}

// The single-linkage tree of the thesis's plf dissimilarity, from R:
//   M <- t(as.matrix(read.delim("tests/data/thesis/thesis-table5.3-plf.tsv", comment.char="#",
//          row.names=1, check.names=FALSE)))
//   S <- outer(1:10, 1:10, Vectorize(function(i, j) sum(pmin(M[i,], M[j,]))))
//   h <- hclust(as.dist(1 - S/max(S)), "single"); h$merge; h$height; h$order
// R prints the heights as 1 - s/306 for s = 170 147 144 142 96 68 65 64 61.
TEST(AnalyzeCluster, JsonExactlyAsRHclust) {
  testing::TempDir dir;
  const auto counts = testing::RunPlavis("analyze counts '" + Thesis("plf") + "' --json");
  const json c = json::parse(counts.out);
  std::string table = "";
  for (const auto& l : c["labels"]) table += "\t" + l.get<std::string>();
  table += "\n";
  for (std::size_t i = 0; i < c["labels"].size(); ++i) {
    table += c["labels"][i].get<std::string>();
    for (const auto& v : c["dissimilarity"][i]) table += "\t" + v.dump();
    table += "\n";
  }
  testing::WriteText(dir / "d.tsv", table);
  const auto r = testing::RunPlavis("analyze cluster '" + (dir / "d.tsv").string() +
                                    "' --method single --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["merge"],
            json::parse("[[-4,-7],[-8,1],[-5,-6],[-9,2],[-10,3],[-3,4],[5,6],[-1,7],[-2,8]]"));
  EXPECT_EQ(j["order"], json::parse("[2,1,10,5,6,3,9,8,4,7]"));
  std::vector<double> height;
  for (const double s : {170, 147, 144, 142, 96, 68, 65, 64, 61}) height.push_back(1 - s / 306);
  ASSERT_EQ(j["height"].size(), height.size());
  for (std::size_t i = 0; i < height.size(); ++i)
    EXPECT_NEAR(j["height"][i].get<double>(), height[i], 1e-15);
}

TEST(AnalyzeCluster, UnknownMethodListsTheNames) {
  testing::TempDir dir;
  testing::WriteText(dir / "d.tsv", "\ta\tb\na\t0\t1\nb\t1\t0\n");
  const auto r =
      testing::RunPlavis("analyze cluster '" + (dir / "d.tsv").string() + "' --method wardd2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("ward.D2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--method"), std::string::npos) << r.err;
}

TEST(AnalyzeTables, EmbeddedThesisReport) {
  testing::TempDir dir;
  const auto r = testing::RunPlavis("analyze tables --out '" + (dir / "rep").string() +
                                    "' --bootstrap 200 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(fs::exists(dir / "rep" / "report.html"));
  EXPECT_TRUE(fs::exists(dir / "rep" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "rep" / "confusion" / "plf.tsv"));
  // The report's figures as files: per condition its confusion heatmap, then per condition
  // its tree (3 + 3); each one a standalone SVG.
  EXPECT_TRUE(fs::exists(dir / "rep" / "figures" / "01.svg"));
  int figures = 0;
  for (const auto& e : fs::directory_iterator(dir / "rep" / "figures")) {
    ++figures;
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u) << e.path();
  }
  EXPECT_EQ(figures, 6);
  ASSERT_EQ(j["conditions"].size(), 3u);
  EXPECT_NEAR(j["conditions"][2]["measures"]["T"].get<double>(), 0.511947973801029, 1e-13);
  // Pooled Sumby-Pollack (tests/r/measures.R).
  EXPECT_NEAR(j["sumby_pollack"]["pooled"][0]["R_vc"].get<double>(), 0.558595962935385, 1e-12);
  EXPECT_NEAR(j["sumby_pollack"]["pooled"][1]["R_vc"].get<double>(), 0.331062981823996, 1e-12);
  // Single-linkage plf tree cut at 0.5: the only merge below 0.5 is (d, z) at 1 - 170/306 =
  // 0.444, so 9 classes; R: cutree(h, h = 0.5) = 1 2 3 4 5 6 4 7 8 9.
  EXPECT_EQ(j["conditions"][2]["tree"]["class_count"], 9);
  EXPECT_EQ(j["conditions"][2]["tree"]["classes"], json::parse("[1,2,3,4,5,6,4,7,8,9]"));
}

const char* kLogHeader =
    "participant\tsession\tblock\ttrial\tcondition\tstimulus\tvowel\taudio_consonant\t"
    "video_consonant\tsnr_db\tresponse\tcorrect\trt_ms\tpractice\tpresented_at\tanswered_at\n";

TEST(AnalyzeLog, SimulatedLogEndToEnd) {
  testing::TempDir dir;
  const std::string log = (dir / "log.tsv").string();
  auto r = testing::RunPlavis("analyze simulate-log --out '" + log + "' --participants 4 --seed 7");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::RunPlavis("analyze log '" + log + "' --out '" + (dir / "rep").string() +
                         "' --bootstrap 100 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["simulated"].get<bool>());
  // 4 participants × 3 sessions × (186 + 4 practice) rows.
  EXPECT_EQ(j["input"]["rows"], 4 * 3 * 190);
  EXPECT_EQ(j["input"]["practice_excluded"], 4 * 3 * 4);
  EXPECT_EQ(j["input"]["trials"], 4 * 3 * 186);
  // McGurk trials (audio b, video g) in the three sessions, 6 SNRs each.
  EXPECT_EQ(j["input"]["incongruent_trials"], 4 * 3 * 6);
  // 3 conditions × 6 SNRs; each group holds 4 participants × 30 congruent stimuli.
  ASSERT_EQ(j["groups"].size(), 18u);
  for (const auto& g : j["groups"]) EXPECT_EQ(g["measures"]["n"], 4 * 30);
  ASSERT_EQ(j["anova"]["effects"].size(), 3u);
  EXPECT_EQ(j["anova"]["effects"][0]["df_effect"], 2);
  EXPECT_EQ(j["anova"]["effects"][0]["df_error"], 6);
  EXPECT_EQ(j["anova"]["effects"][2]["df_effect"], 10);
  EXPECT_TRUE(fs::exists(dir / "rep" / "confusion" / "nil_-24.tsv"));
  EXPECT_TRUE(fs::exists(dir / "rep" / "confusion" / "plf_pooled.tsv"));
}

TEST(AnalyzeLog, EmptyGroupIsReportedAsNoTrials) {
  testing::TempDir dir;
  testing::WriteText(dir / "log.tsv", std::string(kLogHeader) +
                                          "P1\t1\t1\t1\tnil\tx\ta\tb\t\t-6\tb\t1\t700\t0\t\t\n"
                                          "P1\t1\t1\t2\tplf\tx\ta\td\td\t0\td\t1\t700\t0\t\t\n");
  const auto r =
      testing::RunPlavis("analyze log '" + (dir / "log.tsv").string() + "' --json --bootstrap 100");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["groups"].size(), 4u);
  const json& empty = j["groups"][1]["measures"];  // nil at 0 dB
  EXPECT_EQ(j["groups"][1]["by"], json({{"condition", "nil"}, {"snr_db", 0}}));
  EXPECT_TRUE(empty["identification_rate"].is_null());
  EXPECT_EQ(empty["null_reasons"]["identification_rate"], "no trials");
  EXPECT_EQ(j["anova"]["result"], nullptr);
}

TEST(AnalyzeLog, BadRowFailsAndLeavesNoReport) {
  testing::TempDir dir;
  testing::WriteText(dir / "log.tsv", std::string(kLogHeader) +
                                          "P1\t1\t1\t1\tnil\tx\ta\tb\t\t-6\tb\t1\t700\t0\t\t\n"
                                          "P1\t1\t1\t2\tnil\tx\ta\tq\t\t-6\tb\t1\t700\t0\t\t\n");
  const auto r = testing::RunPlavis("analyze log '" + (dir / "log.tsv").string() + "' --out '" +
                                    (dir / "rep").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("log.tsv:3: column 'audio_consonant': unknown label 'q'"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "rep"));
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename().string().find("partial"), std::string::npos) << entry.path();
  }
}

TEST(AnalyzeLog, RequiresAnOutput) {
  testing::TempDir dir;
  testing::WriteText(dir / "log.tsv", std::string(kLogHeader));
  const auto r = testing::RunPlavis("analyze log '" + (dir / "log.tsv").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out DIR or --json is required"), std::string::npos) << r.err;
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"analyze counts", "analyze cluster", "analyze log", "analyze tables",
                          "analyze simulate-log"}) {
    const auto r = testing::RunPlavis(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << r.out;
  }
}

}  // namespace
}  // namespace plavis
