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

/// Element-wise comparison of Eigen matrices with a tolerance (COLMAP's EigenMatrixNear).
::testing::AssertionResult MatrixNear(const Eigen::MatrixXd& actual,
                                      const Eigen::MatrixXd& expected, double tolerance);

}  // namespace plavis::testing
