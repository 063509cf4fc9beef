#pragma once
// Helpers shared by the tests: fixture paths, per-test temporary folders, running the CLI.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "core/error.h"

namespace plavis::testing {

/// Absolute path of a file under tests/data (Ceres's TestFileAbsolutePath).
std::filesystem::path TestData(const std::string& relative);

/// A fresh empty folder for the running test, removed at the end of the test.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Result of running the plavis binary.
struct CommandResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};
/// Runs `plavis <args>` (args already shell-quoted as needed) and captures its output.
CommandResult RunPlavis(const std::string& args);

/// Writes text to a file (test inputs).
void WriteText(const std::filesystem::path& path, const std::string& text);

/// The message of the core::InputError that `f` throws; a test failure (and "") when it throws
/// none. For checks of the message itself, e.g. that an options struct's Check names the field.
template <typename F>
std::string InputErrorOf(const F& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a core::InputError";
  return {};
}

/// Named tolerance for values given with 6 significant digits or computed by R to 1e-10.
inline constexpr double kTight = 1e-9;

// Tolerances of the analysis's values (rates, bits, distances: of order 1 to 10), each named for
// what limits the agreement; a double near 1 rounds by 1.1e-16 per operation.
/// A few roundings: ratios of small counts, sums of a few terms, values written out in full.
inline constexpr double kFewRoundings = 1e-15;
/// A value written with 15 significant digits (by hand or by R), of order 1: half a unit of its
/// last digit is at most 5e-15.
inline constexpr double kPrinted15Digits = 1e-14;
/// The same for entropies of up to 5 bits (the 15th digit is 1e-14 there).
inline constexpr double kPrinted15DigitsBits = 1e-13;
/// R's values (tests/r/measures.R, printed with 15 significant digits) of measures summed over
/// the 100 cells and 3060 trials of a table 5.3 matrix, in another order than the code's.
inline constexpr double kROverTable = 1e-12;
/// The same through d_s = 2^((H(M) − H(s) − H_ε)/ε) (eq. 5.6), which multiplies the rounding of
/// the exponent by d_s · ln 2 / ε (about 10).
inline constexpr double kROverTableThroughExp2 = 1e-11;

/// A study's figure recomputed by the test from the TSV files the command wrote: the same
/// arithmetic over values read back from text, in another order.
inline constexpr double kRecomputedFromFiles = 1e-9;

/// Element-wise comparison of Eigen matrices with a tolerance (COLMAP's EigenMatrixNear).
::testing::AssertionResult MatrixNear(const Eigen::MatrixXd& actual,
                                      const Eigen::MatrixXd& expected, double tolerance);

}  // namespace plavis::testing
