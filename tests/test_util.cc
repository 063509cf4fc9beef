#include "tests/test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace plavis::testing {
namespace fs = std::filesystem;

fs::path TestData(const std::string& relative) {
  const char* root = std::getenv("PLAVIS_TEST_DATA");
  return fs::path(root != nullptr ? root : PLAVIS_TEST_DATA_DIR) / relative;
}

TempDir::TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info != nullptr ? std::string(info->test_suite_name()) + "." + info->name()
                                     : std::string("plavis");
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  static int counter = 0;
  path_ = fs::temp_directory_path() / ("plavis-test-" + name + "-" + std::to_string(::getpid()) +
                                       "-" + std::to_string(counter++));
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

namespace {
std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}
}  // namespace

CommandResult RunPlavis(const std::string& args) {
  const char* bin = std::getenv("PLAVIS_BIN");
  const std::string binary = bin != nullptr ? bin : PLAVIS_BIN_PATH;
  TempDir dir;
  const fs::path out = dir / "stdout";
  const fs::path err = dir / "stderr";
  const std::string command =
      "'" + binary + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = Slurp(out);
  result.err = Slurp(err);
  return result;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

::testing::AssertionResult MatrixNear(const Eigen::MatrixXd& actual,
                                      const Eigen::MatrixXd& expected, double tolerance) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure()
           << "size " << actual.rows() << "x" << actual.cols() << " != expected " << expected.rows()
           << "x" << expected.cols();
  }
  for (Eigen::Index i = 0; i < actual.rows(); ++i) {
    for (Eigen::Index j = 0; j < actual.cols(); ++j) {
      if (std::abs(actual(i, j) - expected(i, j)) > tolerance) {
        return ::testing::AssertionFailure() << "at (" << i << "," << j << "): " << actual(i, j)
                                             << " != expected " << expected(i, j);
      }
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace plavis::testing
