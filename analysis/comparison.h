#pragma once
// McNemar's tests between visual conditions as JSON: `plavis analyze compare` and the mcnemar
// and mcgurk_mcnemar sections of summary.json (docs/FORMATS.md).

#include <string>
#include <vector>

#include "analysis/pairing.h"
#include "analysis/response_log.h"
#include "core/json.h"

namespace plavis::analysis {

/// One test as a JSON object: the `by` values (snr_db as a number), pairs, a, b, c, d,
/// unpaired_a, unpaired_b, chi2, p (the thesis's uncorrected statistic), chi2_corrected,
/// p_corrected (Edwards), p_exact (binomial); chi2 and p are null, with `reason`, when b + c = 0.
core::Json McNemarJson(const std::vector<std::string>& by, const PairedComparison& comparison);

/// Adds p_holm, p_corrected_holm and p_exact_holm to the tests of one family (Holm 1979 on each
/// form of p; a null p counts as 1 for the others and stays null).
void AddHolm(const std::vector<core::Json*>& family);

struct CompareOptions {
  std::string a, b;  ///< the two conditions
  PairingOptions pairing;
};

/// `plavis analyze compare`: McNemar between two conditions, one test per combination of the
/// `by` values (one pooled test without `by`), Holm-adjusted over those tests. The object holds
/// condition_a, condition_b, trials ("selection" or "mcgurk"), selection, by, success (what a
/// success is), and tests.
core::Json CompareJson(const LogCube& cube, const CompareOptions& options);

/// The cube's trial selection as summary.json states it.
core::Json SelectionJson(const LogCube& cube);

/// A value of `column` as summary.json writes it: a number for snr_db (null when empty), the
/// text of the log otherwise.
core::Json ValueJson(const std::string& column, const std::string& value);

}  // namespace plavis::analysis
