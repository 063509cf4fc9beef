#include "analysis/synthetic_log.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace plavis::analysis {
namespace {

using Names = std::vector<std::string>;

// Experiment I (thesis 5.3): nil, natural, plf, one session each, each with its own errors, at
// the SNRs it is given.
TEST(SyntheticExperimentDesign, ExperimentOneKeepsItsConditionsApart) {
  SyntheticLogOptions options;
  options.snrs_db = {-12, 0};
  const SyntheticExperiment design = SyntheticExperimentDesign(1, options);
  EXPECT_EQ(design.conditions, (Names{"nil", "natural", "plf"}));
  EXPECT_EQ(design.error_tables, (Names{"nil", "natural", "plf"}));
  EXPECT_EQ(design.options.snrs_db, (std::vector<double>{-12, 0}));
  EXPECT_FALSE(design.options.mixed_session);
}

// Experiment II (thesis 5.5.1): ground truth and three trackers, all point-light, at -24, -18
// and 0 dB, in one mixed session; the other options are the caller's.
TEST(SyntheticExperimentDesign, ExperimentTwoMixesFourPointLightSystems) {
  SyntheticLogOptions options;
  options.participants = 5;
  options.seed = 11;
  const SyntheticExperiment design = SyntheticExperimentDesign(2, options);
  EXPECT_EQ(design.conditions, (Names{"ground_truth", "tex_lin", "tex_cst", "la_lin"}));
  EXPECT_EQ(design.error_tables, (Names{"plf", "plf", "plf", "plf"}));
  EXPECT_EQ(design.options.snrs_db, (std::vector<double>{-24, -18, 0}));
  EXPECT_TRUE(design.options.mixed_session);
  EXPECT_EQ(design.options.participants, 5);
  EXPECT_EQ(design.options.seed, 11u);
}

TEST(SyntheticExperimentDesign, OtherExperimentsAreAnError) {
  try {
    SyntheticExperimentDesign(3, {});
    ADD_FAILURE() << "no error for experiment 3";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--experiment: expected 1 or 2, got 3");
  }
}

}  // namespace
}  // namespace plavis::analysis
