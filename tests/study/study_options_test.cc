// The study's options: parsing of the CLI's lists and the checks (each message names its option).
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "core/error.h"
#include "corpora/study/study_options.h"
#include "corpora/study/study_parallel.h"
#include "corpora/study/study_paths.h"

namespace plavis::study {
namespace {

using tracker::AppearanceKind;

TEST(StudyOptions, ParsesListsInTheGivenOrderWithoutRepeats) {
  EXPECT_EQ(ParseLooks("teleconference, beads,teleconference"),
            (std::vector<std::string>{"teleconference", "beads"}));
  EXPECT_EQ(ParseKinds("la_lin,tex_lin,la_lin"),
            (std::vector<AppearanceKind>{AppearanceKind::kLaLin, AppearanceKind::kTexLin}));
  EXPECT_EQ(ParseSentenceCount("all"), 77);
  EXPECT_EQ(ParseSentenceCount(" 10 "), 10);
  EXPECT_EQ(ParseSentenceCount("77"), 77);
}

TEST(StudyOptions, RejectsBadValuesNamingTheOption) {
  const auto message = [](auto f) {
    try {
      f();
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { ParseLooks("beads,studio"); }).find("--looks: 'studio'"),
            std::string::npos);
  EXPECT_NE(message([] { ParseKinds("tex_lin,tex"); }).find("--kinds"), std::string::npos);
  EXPECT_NE(message([] { ParseSentenceCount("0"); }).find("--sentences: '0'"), std::string::npos);
  EXPECT_NE(message([] { ParseSentenceCount("78"); }).find("1 to 77"), std::string::npos);
  EXPECT_NE(message([] { ParseSentenceCount("ten"); }).find("--sentences"), std::string::npos);
  StudyOptions o;
  o.out = "x";
  o.model = "m";  // without --session
  EXPECT_NE(message([&] { o.Check(); }).find("--model and --session"), std::string::npos);
  o.model.clear();
  o.threads = 0;
  EXPECT_NE(message([&] { o.Check(); }).find("--threads"), std::string::npos);
  o.threads = 2;
  o.out.clear();
  EXPECT_NE(message([&] { o.Check(); }).find("--out"), std::string::npos);
}

TEST(StudyOptions, QuickKeepsTwoSentencesAndTheFirstLook) {
  StudyOptions o;
  o.out = "x";
  o.quick = true;
  const StudyOptions q = o.Effective();
  EXPECT_EQ(q.sentences, 2);
  EXPECT_EQ(q.looks, std::vector<std::string>{"beads"});
  EXPECT_EQ(q.kinds.size(), 4u);  // the four kinds (docs/TRACKING.md, --quick)
  o.quick = false;
  EXPECT_EQ(o.Effective().sentences, 10);  // the default: 10 sentences
  EXPECT_EQ(o.Effective().looks.size(), 2u);
}

TEST(StudyPaths, WritesPathsInsideTheStudyRelativeToIt) {
  EXPECT_EQ(RelativeTo("/tmp/S.partial-1/sentences/beads/01", "/tmp/S.partial-1"),
            "sentences/beads/01");
  EXPECT_EQ(RelativeTo("/data/model", "/tmp/S.partial-1"), "/data/model");
  core::Json j = {{"file", "/tmp/S.partial-1/visemes/truth.tsv"},
                  {"source", "the truth's cost column (/tmp/S.partial-1/a.tsv): x"},
                  {"list", {"/tmp/S.partial-1/b", 3, "/elsewhere/c"}}};
  RelativisePaths(j, "/tmp/S.partial-1");
  EXPECT_EQ(j["file"], "visemes/truth.tsv");
  EXPECT_EQ(j["source"], "the truth's cost column (a.tsv): x");
  EXPECT_EQ(j["list"][0], "b");
  EXPECT_EQ(j["list"][1], 3);
  EXPECT_EQ(j["list"][2], "/elsewhere/c");
}

TEST(StudyParallel, RunsEveryItemOnceAndReleasesEachThread) {
  std::vector<std::atomic<int>> runs(37);
  std::atomic<int> exits{0};
  std::mutex mutex;
  std::set<std::thread::id> ids;
  ParallelFor(
      37, 3,
      [&](int i) {
        ++runs[static_cast<std::size_t>(i)];
        std::lock_guard lock(mutex);
        ids.insert(std::this_thread::get_id());
      },
      [&] { ++exits; });
  for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
  EXPECT_EQ(exits.load(), 3);  // one release per worker thread
  EXPECT_EQ(ids.count(std::this_thread::get_id()), 0u);
  EXPECT_LE(ids.size(), 3u);
}

TEST(StudyParallel, RethrowsTheFailureAfterJoining) {
  std::atomic<int> exits{0};
  EXPECT_THROW(ParallelFor(
                   8, 2,
                   [](int i) {
                     if (i == 0) throw core::InputError("item 0");
                   },
                   [&] { ++exits; }),
               core::InputError);
  EXPECT_EQ(exits.load(), 2);
}

}  // namespace
}  // namespace plavis::study
