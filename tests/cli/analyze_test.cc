// End-to-end tests of `plavis analyze`: the machine-readable contract (docs/CLI.md), exit codes,
// messages, and that failures leave no half-written output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace plavis {
namespace {

using plavis::testing::kFewRoundings;
using plavis::testing::kPrinted15Digits;
using plavis::testing::kPrinted15DigitsBits;
using plavis::testing::kROverTable;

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
  EXPECT_NEAR(j["error_rate"].get<double>(), 0.329411764705882, kPrinted15Digits);
  EXPECT_NEAR(j["identification_rate"].get<double>(), 2052.0 / 3060, kPrinted15Digits);
  EXPECT_NEAR(j["H_s"].get<double>(), 3.32192809488736, kPrinted15DigitsBits);
  EXPECT_NEAR(j["H_r"].get<double>(), 3.29854807928565, kPrinted15DigitsBits);
  EXPECT_NEAR(j["H_M"].get<double>(), 4.91982181688272, kPrinted15DigitsBits);
  EXPECT_NEAR(j["H_error"].get<double>(), 0.914324246431782, kPrinted15DigitsBits);
  EXPECT_NEAR(j["I"].get<double>(), 1.7006543572903, kROverTable);
  EXPECT_NEAR(j["T"].get<double>(), 0.511947973801029, kPrinted15DigitsBits);
  EXPECT_NEAR(j["error_dispersion"].get<double>(), 4.21379936105437, kROverTable);
  // Table 5.4, row z: 26 16 61 170 49 41 306 147 142 44 (labels order).
  EXPECT_EQ(j["similarity"][6], json({26, 16, 61, 170, 49, 41, 306, 147, 142, 44}));
  EXPECT_NEAR(j["dissimilarity"][6][7].get<double>(), 1 - 147.0 / 306, kFewRoundings);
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
    EXPECT_NEAR(j["height"][i].get<double>(), height[i], kFewRoundings);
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
  EXPECT_NEAR(j["conditions"][2]["measures"]["T"].get<double>(), 0.511947973801029,
              kPrinted15DigitsBits);
  // Pooled Sumby-Pollack (tests/r/measures.R).
  EXPECT_NEAR(j["sumby_pollack"]["pooled"][0]["R_vc"].get<double>(), 0.558595962935385,
              kROverTable);
  EXPECT_NEAR(j["sumby_pollack"]["pooled"][1]["R_vc"].get<double>(), 0.331062981823996,
              kROverTable);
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

// ---- the trial selection, groupings and types of summary.json -------------------------------

/// A simulated log of experiment I (4 participants; 30 congruent stimuli and 1 McGurk stimulus
/// per condition and SNR) and its summary with the given options.
json SimulatedSummary(const testing::TempDir& dir, const std::string& options) {
  const std::string log = (dir / "log.tsv").string();
  if (!fs::exists(log)) {
    const auto r =
        testing::RunPlavis("analyze simulate-log --out '" + log + "' --participants 4 --seed 7");
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  const auto r = testing::RunPlavis("analyze log '" + log + "' --json --bootstrap 100 " + options);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json();
}

/// The sum of a column of participant_rates.
double SumOf(const json& columns, const char* key) {
  double sum = 0;
  for (const auto& v : columns[key]) sum += v.get<double>();
  return sum;
}

TEST(AnalyzeLog, EverySectionCountsTheSameTrials) {
  testing::TempDir dir;
  const json base = SimulatedSummary(dir, "");
  const json all = SimulatedSummary(dir, "--include-incongruent");
  ASSERT_FALSE(base.is_null());
  ASSERT_FALSE(all.is_null());
  // 4 participants × 3 conditions × 6 SNRs × 30 congruent stimuli, + 1 McGurk trial per cell.
  EXPECT_EQ(base["selection"]["trials"], 4 * 3 * 6 * 30);
  EXPECT_EQ(all["selection"]["trials"], 4 * 3 * 6 * 31);
  EXPECT_EQ(all["selection"]["include_incongruent"], true);
  for (const json* j : {&base, &all}) {
    const double trials = (*j)["selection"]["trials"].get<double>();
    double groups = 0, conditions = 0;
    for (const auto& g : (*j)["groups"]) groups += g["measures"]["n"].get<double>();
    for (const auto& c : (*j)["conditions"]) conditions += c["measures"]["n"].get<double>();
    EXPECT_EQ(groups, trials);
    EXPECT_EQ(conditions, trials);
    EXPECT_EQ(SumOf((*j)["participant_rates"], "n"), trials);
    // McNemar: every trial of a condition pair is paired (each stimulus once per condition).
    for (const auto& t : (*j)["mcnemar"]["pooled"]) EXPECT_EQ(t["pairs"], trials / 3);
  }
  for (const auto& n : all["participant_rates"]["n"]) EXPECT_EQ(n, 31);
  // The ANOVA is computed from those rates: with the McGurk trials its F changes.
  EXPECT_NE(base["anova"]["effects"][0]["F"], all["anova"]["effects"][0]["F"]);
  EXPECT_NE(base["sumby_pollack"]["by_participant"][0]["T_AV"],
            all["sumby_pollack"]["by_participant"][0]["T_AV"]);
  // The video consonant as the stimulus: a McGurk trial (video g) is correct when answered g.
  const json video = SimulatedSummary(dir, "--include-incongruent --stimulus video");
  EXPECT_EQ(video["selection"]["stimulus"], "video");
  EXPECT_NE(SumOf(video["participant_rates"], "correct"),
            SumOf(all["participant_rates"], "correct"));
}

TEST(AnalyzeLog, SnrIsANumberEverywhere) {
  testing::TempDir dir;
  const json j = SimulatedSummary(dir, "");
  int seen = 0;
  const std::function<void(const json&)> walk = [&](const json& v) {
    if (v.is_object()) {
      for (const auto& [k, x] : v.items()) {
        if (k == "snr_db") {
          ++seen;
          if (x.is_array()) {
            for (const auto& e : x) EXPECT_TRUE(e.is_number()) << e;
          } else {
            EXPECT_TRUE(x.is_number()) << x;
          }
        }
        walk(x);
      }
    } else if (v.is_array()) {
      for (const auto& x : v) walk(x);
    }
  };
  walk(j);
  // input, groups[].by, by_condition_snr, participant_rates (a column), sumby_pollack.by_snr,
  // anova.pairwise, mcnemar.by_snr, mcgurk, mcgurk_mcnemar; options.by's values are names.
  EXPECT_GT(seen, 1 + 18 + 18 + 1 + 12 + 18 + 18 + 18);
  EXPECT_EQ(j["input"]["snr_db"], json({-24, -18, -12, -6, 0, 6}));
}

TEST(AnalyzeLog, GroupsByParticipantAndSession) {
  testing::TempDir dir;
  const json j = SimulatedSummary(dir, "--by participant,condition");
  ASSERT_EQ(j["groups"].size(), 4u * 3);
  // Each participant and condition: 6 SNRs × 30 congruent stimuli.
  for (const auto& g : j["groups"]) EXPECT_EQ(g["measures"]["n"], 180);
  EXPECT_EQ(j["groups"][0]["by"], json({{"participant", "sim-P01"}, {"condition", "nil"}}));
  // One participant per group: no participant-bootstrap interval, and the reason why.
  EXPECT_TRUE(j["groups"][0]["measures"]["ci95_T"].is_null());
  EXPECT_NE(j["groups"][0]["measures"]["null_reasons"]["ci95_T"].get<std::string>().find(
                "one participant per group"),
            std::string::npos);
  // The pooled conditions still have them.
  EXPECT_TRUE(j["conditions"][0]["measures"]["ci95_T"].is_array());
  // Sessions: the simulated log runs one condition per session, so a session's interval is
  // its condition's (the same participants drawn).
  const json s = SimulatedSummary(dir, "--by session");
  ASSERT_EQ(s["groups"].size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s["groups"][i]["measures"]["ci95_identification_rate"],
              s["conditions"][i]["measures"]["ci95_identification_rate"]);
  }
  // A column the log does not have.
  const auto r = testing::RunPlavis("analyze log '" + (dir / "log.tsv").string() +
                                    "' --json --by condition,listener");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no column 'listener' to group by (the log's columns: participant, "),
            std::string::npos)
      << r.err;
}

TEST(AnalyzeLog, BootstrapUnits) {
  testing::TempDir dir;
  const json participant = SimulatedSummary(dir, "");
  const json trial = SimulatedSummary(dir, "--bootstrap-unit trial");
  EXPECT_EQ(participant["options"]["bootstrap_unit"], "participant");
  EXPECT_EQ(trial["options"]["bootstrap_unit"], "trial");
  EXPECT_NE(participant["conditions"][0]["measures"]["ci95_T"],
            trial["conditions"][0]["measures"]["ci95_T"]);
  const auto r = testing::RunPlavis("analyze log '" + (dir / "log.tsv").string() +
                                    "' --json --bootstrap-unit subject");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--bootstrap-unit: expected 'participant' or 'trial', got 'subject'"),
            std::string::npos)
      << r.err;
}

// Experiment II (thesis 5.5): one mixed session of the four point-light conditions at three
// SNRs, 17 participants; 372 trials each (4 × (3 vowels × 10 consonants × 3 SNRs + 3 McGurk)).
TEST(AnalyzeLog, ExperimentTwoReport) {
  testing::TempDir dir;
  const std::string log = (dir / "exp2.tsv").string();
  auto r = testing::RunPlavis("analyze simulate-log --experiment 2 --out '" + log + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::RunPlavis("analyze log '" + log + "' --out '" + (dir / "rep").string() +
                         "' --bootstrap 200 --json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["input"]["trials"], 17 * 372);
  EXPECT_EQ(j["input"]["participant_sessions"], 17);  // one session each
  // The systems in the thesis's order, whatever the log's order of first appearance.
  EXPECT_EQ(j["input"]["conditions"], json({"ground_truth", "tex_lin", "tex_cst", "la_lin"}));
  EXPECT_EQ(j["input"]["snr_db"], json({-24, -18, 0}));
  // Fig. 5.7: rate and dispersion per system and SNR; fig. 5.8: a tree each.
  ASSERT_EQ(j["by_condition_snr"].size(), 12u);
  for (const auto& row : j["by_condition_snr"]) {
    EXPECT_EQ(row["measures"]["n"], 17 * 30);
    EXPECT_TRUE(row["tree"].contains("merge"));
  }
  // The thesis's ANOVA: F(3, 48) for the systems, F(2, 32) for the SNR (17 participants).
  ASSERT_EQ(j["anova"]["effects"].size(), 3u);
  EXPECT_EQ(j["anova"]["effects"][0]["df_effect"], 3);
  EXPECT_EQ(j["anova"]["effects"][0]["df_error"], 48);
  EXPECT_EQ(j["anova"]["effects"][1]["df_effect"], 2);
  EXPECT_EQ(j["anova"]["effects"][1]["df_error"], 32);
  // McNemar between systems: 6 pairs, each over 17 × 30 stimuli per SNR.
  ASSERT_EQ(j["mcnemar"]["pooled"].size(), 6u);
  ASSERT_EQ(j["mcnemar"]["by_snr"].size(), 18u);
  for (const auto& t : j["mcnemar"]["by_snr"]) EXPECT_EQ(t["pairs"], 17 * 30);
  // Table 5.7: aba-aga per system and SNR, and the congruent aba and aga references.
  int incongruent = 0, references = 0;
  for (const auto& row : j["mcgurk"]) {
    EXPECT_EQ(row["n"], 17);
    (row["incongruent"].get<bool>() ? incongruent : references) += 1;
  }
  EXPECT_EQ(incongruent, 4 * 3);
  EXPECT_EQ(references, 4 * 2 * 3);
  ASSERT_EQ(j["mcgurk_mcnemar"].size(), 18u);
  for (const auto& t : j["mcgurk_mcnemar"]) EXPECT_EQ(t["pairs"], 17);
  // No audio-only condition: Sumby-Pollack says so instead of failing.
  EXPECT_EQ(j["sumby_pollack"]["reason"],
            "no trials in the audio-only condition 'nil' (see --audio-only)");
  std::ifstream in(dir / "rep" / "report.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* heading :
       {"Identification rate (fig. 5.3 / 5.7, left)", "McNemar's tests between conditions",
        "McGurk stimuli (tables 5.5-5.7)", "McNemar between conditions on the McGurk stimuli",
        "la_lin (all SNRs)", "ground_truth at -18 dB"}) {
    EXPECT_NE(html.find(heading), std::string::npos) << heading;
  }
  // Figures: 2 curves, 4 heatmaps, 4 pooled trees and 12 trees per SNR.
  int figures = 0;
  for (const auto& e : fs::directory_iterator(dir / "rep" / "figures"))
    figures += e.is_regular_file();
  EXPECT_EQ(figures, 22);
}

// ---- analyze compare ---------------------------------------------------------------------------

TEST(AnalyzeCompare, MatchesRPerSnr) {
  // Expected: tests/r/paired_fixtures.R, lines compare_snr (mcnemar.test, binom.test, p.adjust).
  const std::string log = testing::TestData("analysis-r/exp2-log.tsv").string();
  const auto r = testing::RunPlavis("analyze compare '" + log +
                                    "' --conditions ground_truth,tex_lin --by snr_db --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  std::ifstream in(testing::TestData("analysis-r/exp2-expected.tsv"));
  std::vector<std::vector<std::string>> expected;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("compare_snr\t", 0) != 0) continue;
    std::vector<std::string> f;
    for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = line.find('\t', a);
      if (b == std::string::npos) b = line.size();
      f.push_back(line.substr(a, b - a));
    }
    expected.push_back(f);
  }
  ASSERT_EQ(expected.size(), 3u);
  ASSERT_EQ(j["tests"].size(), 3u);
  const char* keys[] = {"pairs",       "a",
                        "b",           "c",
                        "d",           "unpaired_a",
                        "unpaired_b",  "chi2",
                        "p",           "chi2_corrected",
                        "p_corrected", "p_exact",
                        "p_holm",      "p_corrected_holm",
                        "p_exact_holm"};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(j["tests"][i]["snr_db"].get<double>(), std::stod(expected[i][1]));
    for (std::size_t k = 0; k < 15; ++k) {
      const double e = std::stod(expected[i][4 + k]);
      EXPECT_NEAR(j["tests"][i][keys[k]].get<double>(), e, 1e-10 * std::abs(e)) << keys[k];
    }
  }
  EXPECT_EQ(j["condition_a"], "ground_truth");
  EXPECT_EQ(j["selection"]["include_incongruent"], false);
}

TEST(AnalyzeCompare, ReadableTableMcGurkAndErrors) {
  const std::string log = testing::TestData("analysis-r/exp2-log.tsv").string();
  auto r = testing::RunPlavis("analyze compare '" + log + "' --conditions tex_cst,la_lin");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("McNemar tex_cst vs la_lin (selection; success: the response is the "
                        "audio consonant)\n",
                        0),
            0u)
      << r.out;
  r = testing::RunPlavis("analyze compare '" + log +
                         "' --conditions tex_cst,la_lin --mcgurk --by snr_db --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = json::parse(r.out);
  EXPECT_EQ(m["trials"], "mcgurk");
  // 9 participants, one McGurk stimulus per SNR; P05 saw it twice in la_lin at -18 dB.
  ASSERT_EQ(m["tests"].size(), 3u);
  EXPECT_EQ(m["tests"][1]["pairs"], 9);
  EXPECT_EQ(m["tests"][1]["unpaired_b"], 1);
  r = testing::RunPlavis("analyze compare '" + log + "' --conditions tex_cst");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--conditions: expected two conditions A,B, got 'tex_cst'"),
            std::string::npos)
      << r.err;
  r = testing::RunPlavis("analyze compare '" + log + "' --conditions tex_cst,plf");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no condition 'plf' in the log (conditions: "), std::string::npos) << r.err;
  r = testing::RunPlavis("analyze compare '" + log + "' --conditions tex_cst,la_lin --by block");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--by: cannot split pairs by 'block'"), std::string::npos) << r.err;
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"analyze counts", "analyze cluster", "analyze log", "analyze tables",
                          "analyze simulate-log", "analyze compare"}) {
    const auto r = testing::RunPlavis(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << r.out;
  }
}

}  // namespace
}  // namespace plavis
