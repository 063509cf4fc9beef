// McNemar's tests, per-participant rates and the ANOVA of a simulated experiment-II log,
// against base R. The log and every expected value come from tests/r/paired_fixtures.R (R's
// own random numbers, mcnemar.test, binom.test, p.adjust, aov): nothing here is computed by
// plavis on both sides.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/features.h"
#include "analysis/response_log.h"
#include "analysis/summary.h"
#include "core/text.h"
#include "tests/test_util.h"

namespace plavis::analysis {
namespace {

using core::Json;

std::vector<std::vector<std::string>> Expected(const std::string& keyword) {
  std::ifstream in(testing::TestData("analysis-r/exp2-expected.tsv"));
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    for (const auto f : core::Split(line, '\t')) fields.emplace_back(f);
    if (!fields.empty() && fields[0] == keyword) rows.push_back(fields);
  }
  return rows;
}

/// R's number (or NA) against plavis's JSON value (or null), to 1e-10 relative.
void ExpectValue(const std::string& r, const Json& v, const std::string& what) {
  if (r == "NA") {
    EXPECT_TRUE(v.is_null()) << what << " = " << v.dump();
    return;
  }
  ASSERT_TRUE(v.is_number()) << what << " = " << v.dump();
  const double expected = *core::ParseDouble(r);
  EXPECT_NEAR(v.get<double>(), expected, 1e-10 * std::abs(expected) + 1e-300) << what;
}

const char* kColumns[] = {"pairs",       "a",
                          "b",           "c",
                          "d",           "unpaired_a",
                          "unpaired_b",  "chi2",
                          "p",           "chi2_corrected",
                          "p_corrected", "p_exact",
                          "p_holm",      "p_corrected_holm",
                          "p_exact_holm"};

/// Compares the 15 columns of an expected McNemar line from `first` with a test. `swapped`:
/// plavis lists the two conditions the other way round (its conditions come in the log's order
/// of first appearance), so b and c, and the unpaired counts, trade places.
void ExpectTest(const std::vector<std::string>& line, std::size_t first, const Json& test,
                bool swapped) {
  ASSERT_EQ(line.size(), first + 15);
  for (std::size_t i = 0; i < 15; ++i) {
    std::size_t j = i;
    if (swapped && (i == 2 || i == 5)) j = i + 1;
    if (swapped && (i == 3 || i == 6)) j = i - 1;
    ExpectValue(line[first + j], test[kColumns[i]],
                line[0] + " " + test.dump() + " " + kColumns[i]);
  }
}

class ExperimentTwoLog : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const FeatureTable inventory =
        FeatureTable::Read(testing::TestData("../../corpora/data/consonants-fr.tsv").string());
    LogOptions log_options;
    log_options.quiet = true;
    const LogCube cube = ReadResponseLog(testing::TestData("analysis-r/exp2-log.tsv").string(),
                                         inventory, log_options);
    SummaryOptions options;
    options.bootstrap.replicates = 100;
    summary_ = new Json(SummarizeLog(cube, inventory, options));
  }
  static void TearDownTestSuite() { delete summary_; }
  static const Json& summary() { return *summary_; }

 private:
  static Json* summary_;
};
Json* ExperimentTwoLog::summary_ = nullptr;

/// The test of conditions a and b (in either order) at `snr`; *swapped when listed as b, a.
const Json* Find(const Json& rows, const std::string& a, const std::string& b,
                 const std::optional<double>& snr, bool* swapped) {
  for (const auto& r : rows) {
    if (snr && r["snr_db"].get<double>() != *snr) continue;
    if (r["condition_a"] == a && r["condition_b"] == b) {
      *swapped = false;
      return &r;
    }
    if (r["condition_a"] == b && r["condition_b"] == a) {
      *swapped = true;
      return &r;
    }
  }
  return nullptr;
}

TEST_F(ExperimentTwoLog, McNemarPooledAsR) {
  const auto expected = Expected("mcnemar_pooled");
  ASSERT_EQ(expected.size(), 6u);  // every two of the four systems
  const Json& pooled = summary()["mcnemar"]["pooled"];
  ASSERT_EQ(pooled.size(), expected.size());
  for (const auto& line : expected) {
    bool swapped;
    const Json* t = Find(pooled, line[1], line[2], std::nullopt, &swapped);
    ASSERT_NE(t, nullptr) << line[1] << " " << line[2];
    ExpectTest(line, 3, *t, swapped);
  }
}

TEST_F(ExperimentTwoLog, McNemarPerSnrAsR) {
  const auto expected = Expected("mcnemar_snr");
  ASSERT_EQ(expected.size(), 18u);  // 6 pairs × 3 SNRs
  const Json& by_snr = summary()["mcnemar"]["by_snr"];
  ASSERT_EQ(by_snr.size(), expected.size());
  for (const auto& line : expected) {
    bool swapped;
    const Json* t = Find(by_snr, line[2], line[3], *core::ParseDouble(line[1]), &swapped);
    ASSERT_NE(t, nullptr) << line[1] << " " << line[2] << " " << line[3];
    ExpectTest(line, 4, *t, swapped);
  }
}

TEST_F(ExperimentTwoLog, McGurkMcNemarAsR) {
  const auto expected = Expected("mcgurk_mcnemar");
  ASSERT_EQ(expected.size(), 18u);
  const Json& rows = summary()["mcgurk_mcnemar"];
  ASSERT_EQ(rows.size(), expected.size());
  for (const auto& line : expected) {
    bool swapped;
    const Json* t = Find(rows, line[2], line[3], *core::ParseDouble(line[1]), &swapped);
    ASSERT_NE(t, nullptr) << line[1] << " " << line[2] << " " << line[3];
    EXPECT_EQ((*t)["vowel"], "a");
    EXPECT_EQ((*t)["audio"], "b");
    EXPECT_EQ((*t)["video"], "g");
    ExpectTest(line, 4, *t, swapped);
  }
}

TEST_F(ExperimentTwoLog, ParticipantRatesAsR) {
  const auto expected = Expected("rate");
  const Json& rates = summary()["participant_rates"];  // columns
  ASSERT_EQ(rates["n"].size(), expected.size());       // 9 participants × 4 systems × 3 SNRs
  ASSERT_EQ(rates["n"].size(), 9u * 4 * 3);
  std::map<std::string, std::size_t> by_key;
  for (std::size_t i = 0; i < rates["n"].size(); ++i) {
    by_key[rates["participant"][i].get<std::string>() + " " +
           rates["condition"][i].get<std::string>() + " " +
           core::Format("%g", rates["snr_db"][i].get<double>())] = i;
  }
  for (const auto& line : expected) {
    const auto it = by_key.find(line[1] + " " + line[2] + " " + line[3]);
    ASSERT_NE(it, by_key.end()) << line[1] << " " << line[2] << " " << line[3];
    EXPECT_EQ(rates["n"][it->second].get<double>(), *core::ParseDouble(line[4]));
    EXPECT_EQ(rates["correct"][it->second].get<double>(), *core::ParseDouble(line[5]));
  }
}

TEST_F(ExperimentTwoLog, AnovaAsR) {
  const auto expected = Expected("anova");
  ASSERT_EQ(expected.size(), 3u);
  const Json& effects = summary()["anova"]["effects"];
  ASSERT_EQ(effects.size(), 3u);
  const std::map<std::string, std::string> names = {
      {"condition", "condition"}, {"snr", "snr_db"}, {"condition:snr", "condition:snr_db"}};
  for (const auto& line : expected) {
    const Json* e = nullptr;
    for (const auto& x : effects) {
      if (x["effect"] == names.at(line[1])) e = &x;
    }
    ASSERT_NE(e, nullptr) << line[1];
    ExpectValue(line[2], (*e)["df_effect"], line[1] + " df");
    ExpectValue(line[3], (*e)["df_error"], line[1] + " df_error");
    ExpectValue(line[4], (*e)["F"], line[1] + " F");
    ExpectValue(line[5], (*e)["p"], line[1] + " p");
  }
}

}  // namespace
}  // namespace plavis::analysis
