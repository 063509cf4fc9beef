#pragma once
// Statistical tests of the thesis's analyses (5.4.2): McNemar, repeated-measures ANOVA with
// Greenhouse-Geisser correction, paired t-tests with Holm adjustment. Distributions come from
// Boost.Math.

#include <optional>
#include <string>
#include <vector>

namespace plavis::analysis {

/// McNemar's test on the two discordant counts a and b of a paired 2×2 table.
struct McNemarResult {
  double a = 0, b = 0;
  std::optional<double> chi2;  ///< (a-b)²/(a+b), 1 df (thesis footnote 62); null if a+b = 0
  std::optional<double> p;     ///< upper χ²(1) tail of chi2
  /// max(0, |a-b|-1)²/(a+b), Edwards' continuity correction (0 when a = b, as R's
  /// mcnemar.test, which applies no correction then)
  std::optional<double> chi2_corrected;
  std::optional<double> p_corrected;
  double p_exact = 1;  ///< two-sided exact binomial p (b ~ Bin(a+b, 1/2))
};
/// Throws InputError unless a and b are non-negative whole numbers.
McNemarResult McNemar(double a, double b);

/// McNemar from paired binary outcomes (same participants/items in two conditions): a counts
/// pairs correct in x but not in y, b the reverse. Throws InputError if sizes differ.
McNemarResult McNemarPaired(const std::vector<bool>& x, const std::vector<bool>& y);

/// Data of a within-subject design: values[subject][cell], cells in row-major order of the
/// factors (the last factor varies fastest). One or two factors.
struct WithinSubjectData {
  std::vector<std::string> factor_names;         ///< 1 or 2 names
  std::vector<std::vector<std::string>> levels;  ///< levels of each factor
  std::vector<std::vector<double>> values;       ///< one row per subject, all cells present
};

/// One effect of a repeated-measures ANOVA.
struct AnovaEffect {
  std::string name;  ///< factor name, or "A:B" for the interaction
  double df_effect = 0, df_error = 0;
  double ss_effect = 0, ss_error = 0;
  double F = 0;
  double p = 1;
  double partial_eta2 = 0;  ///< SS_effect / (SS_effect + SS_error)
  double gg_epsilon = 1;    ///< Greenhouse-Geisser ε (1 for a 2-level effect)
  double p_gg = 1;          ///< p with both dfs multiplied by ε
};

struct RepeatedMeasuresAnova {
  int subjects = 0;
  std::vector<AnovaEffect> effects;  ///< A, then B and A:B for two factors
};

/// Univariate repeated-measures ANOVA (subjects as a random factor, each effect tested against
/// its own subject × effect error term, as R's aov(y ~ A*B + Error(subject/(A*B)))). ε from the
/// covariance of orthonormal contrasts of the effect. Throws InputError for fewer than 2
/// subjects, a factor with fewer than 2 levels, missing or non-finite cells (messages number
/// subjects and cells from 1). If an effect's error SS is 0 (every subject has the same
/// contrast scores, up to rounding), F = +inf, p = p_gg = 0 and η² = 1, or F = p = η² = NaN if
/// its SS is 0 too; ε is then NaN for an effect of more than 1 df.
RepeatedMeasuresAnova RmAnova(const WithinSubjectData& data);

/// Paired t-test of x - y (two-sided, as R's t.test(x, y, paired = TRUE)). Throws InputError
/// if the sizes differ, for fewer than 2 pairs, non-finite values, or constant differences.
struct PairedTResult {
  double mean_difference = 0;
  double t = 0;
  double df = 0;
  double p = 1;
  double ci_low = 0, ci_high = 0;  ///< 95 % interval of the mean difference
};
PairedTResult PairedTTest(const std::vector<double>& x, const std::vector<double>& y);

/// Holm's step-down adjustment (Holm 1979; R's p.adjust(method = "holm")), same order as input.
/// Throws InputError for a value outside [0, 1] or NaN.
std::vector<double> HolmAdjust(const std::vector<double>& p);

/// Upper tail of the χ² distribution with `df` degrees of freedom (Boost.Math). Throws
/// InputError for df not positive and finite, or x NaN.
double ChiSquaredUpperTail(double x, double df);

}  // namespace plavis::analysis
