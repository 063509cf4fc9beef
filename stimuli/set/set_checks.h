#pragma once
// The stimulus set's pass/fail checks: the worst cases over the manifest's rows, held against
// the build options' limits (SetBuildOptions).

#include <string>
#include <vector>

#include "stimuli/set/builder.h"
#include "stimuli/set/manifest.h"

namespace plavis::stimuli {

/// The worst cases over `rows`: max |achieved − target| SNR; with `checked` (the files were
/// decoded back, the rows' decode-back fields set) also max |delivered − target| SNR, max
/// |measured A/V offset| and max |video − audio duration| × fps, and the file of the worst
/// delivered SNR in `worst_delivered_file` (the last one of equal errors; may be null).
ManifestChecks FindWorstCases(const std::vector<ManifestRow>& rows, bool checked,
                              std::string* worst_delivered_file);

/// Throws core::Error naming the check, the worst value and the limit (and for the delivered
/// SNR `worst_delivered_file`) when a worst case exceeds its limit in `options`; the
/// decode-back limits only apply with options.check.
void EnforceLimits(const ManifestChecks& checks, const std::string& worst_delivered_file,
                   const SetBuildOptions& options);

}  // namespace plavis::stimuli
