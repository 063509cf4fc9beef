// Direct tests of core/atomic_output: a file or folder is either the old one or the complete new
// one, never half-written, and what is left behind after a failure is exactly the old state.
#include "core/atomic_output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::core {
namespace {
namespace fs = std::filesystem;

class AtomicOutputTest : public ::testing::Test {
 protected:
  static std::string Slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::set<std::string> Names() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.insert(entry.path().filename().string());
    }
    return names;
  }
  const std::string pid_ = std::to_string(::getpid());
  plavis::testing::TempDir tmp_;  // removed with the fixture
  const fs::path dir_ = tmp_.path();
};

TEST_F(AtomicOutputTest, AFileAppearsOnlyWhenCommittedUnderItsTemporaryNameBefore) {
  const fs::path out = dir_ / "out.tsv";
  {
    AtomicFile file(out);
    file.stream() << "a\tb\n";
    file.stream().flush();
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(Names(), std::set<std::string>{"out.tsv.tmp-" + pid_});
    file.Commit();
  }
  EXPECT_EQ(Slurp(out), "a\tb\n");
  EXPECT_EQ(Names(), std::set<std::string>{"out.tsv"});
}

TEST_F(AtomicOutputTest, AnUncommittedFileLeavesThePreviousOneAsItWas) {
  const fs::path out = dir_ / "out.tsv";
  WriteFileAtomically(out, "old\n");
  try {
    AtomicFile file(out);
    file.stream() << "new, half written";
    throw std::runtime_error("the writer failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(Slurp(out), "old\n");
  EXPECT_EQ(Names(), std::set<std::string>{"out.tsv"});
}

TEST_F(AtomicOutputTest, WriteFileAtomicallyReplacesTheWholeContent) {
  const fs::path out = dir_ / "sub" / "deeper" / "out.txt";  // parents created
  WriteFileAtomically(out, "a much longer first version\n");
  WriteFileAtomically(out, "short\n");
  EXPECT_EQ(Slurp(out), "short\n");
}

TEST_F(AtomicOutputTest, AFailedRenameThrowsAndLeavesNoTemporaryFile) {
  const fs::path out = dir_ / "taken";
  fs::create_directories(out / "inside");  // a non-empty folder: rename(file, folder) fails
  {
    AtomicFile file(out);
    file.stream() << "x";
    EXPECT_THROW(file.Commit(), Error);
  }
  EXPECT_EQ(Names(), std::set<std::string>{"taken"});
  EXPECT_TRUE(fs::is_directory(out / "inside"));
}

TEST_F(AtomicOutputTest, AFolderIsSwappedWholeOnCommit) {
  const fs::path out = dir_ / "set";
  {
    AtomicDirectory first(out);
    WriteFileAtomically(first.staging() / "a.wav", "1");
    WriteFileAtomically(first.staging() / "b.wav", "2");
    first.Commit();
  }
  {
    AtomicDirectory second(out / "");  // "set/" names the same folder
    EXPECT_EQ(second.staging().filename().string(), "set.partial-" + pid_);
    WriteFileAtomically(second.staging() / "c.wav", "3");
    EXPECT_EQ(Slurp(out / "a.wav"), "1");  // readers still see the old folder
    second.Commit();
  }
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(out)) files.insert(entry.path().filename());
  EXPECT_EQ(files, std::set<std::string>{"c.wav"});  // not a mix of old and new
  EXPECT_EQ(Names(), std::set<std::string>{"set"});  // no .old- or .partial- left
}

TEST_F(AtomicOutputTest, AnUncommittedFolderLeavesThePreviousOneAsItWas) {
  const fs::path out = dir_ / "set";
  fs::create_directories(out);
  WriteFileAtomically(out / "kept.wav", "kept");
  {
    AtomicDirectory partial(out);
    WriteFileAtomically(partial.staging() / "new.wav", "new");
  }
  EXPECT_EQ(Slurp(out / "kept.wav"), "kept");
  EXPECT_FALSE(fs::exists(out / "new.wav"));
  EXPECT_EQ(Names(), std::set<std::string>{"set"});
}

TEST_F(AtomicOutputTest, RefusesAFolderWhereAFileIsNamingIt) {
  const fs::path out = dir_ / "report.html";
  WriteFileAtomically(out, "<html>");
  try {
    AtomicDirectory folder(out);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), out.string() + ": exists and is not a folder");
  }
  EXPECT_EQ(Slurp(out), "<html>");
}

TEST_F(AtomicOutputTest, PrepareOutputParentNamesAParentThatCannotBeAFolder) {
  WriteFileAtomically(dir_ / "plain", "a file, not a folder");
  const fs::path out = dir_ / "plain" / "sub" / "out.tsv";
  try {
    PrepareOutputParent(out);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), out.string() + ": cannot create the folder '" +
                                         (dir_ / "plain" / "sub").string() + "'");
  }
}

TEST_F(AtomicOutputTest, ReadFileReadsBytesAndNamesAMissingFile) {
  WriteFileAtomically(dir_ / "bytes", std::string("a\0b\r\n", 5));
  EXPECT_EQ(ReadFile(dir_ / "bytes"), std::string("a\0b\r\n", 5));
  try {
    ReadFile(dir_ / "missing.tsv");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir_ / "missing.tsv").string() +
                                         ": cannot open for reading: No such file or directory");
  }
}

}  // namespace
}  // namespace plavis::core
