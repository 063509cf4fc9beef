// `plavis serve` as a child process on a real stimulus set (plavis stimuli build --quick):
// SIGKILL in the middle of sessions and a restart lose no acknowledged response, and every
// participant resumes at the right trial; `plavis export` is read by `plavis analyze log`.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "core/atomic_output.h"
#include "core/json.h"
#include "core/text.h"
#include "experiment/design/experiment_design.h"
#include "tests/test_util.h"
// clang-format off
#include <httplib.h>  // after Eigen (test_util.h): <resolv.h>'s macro _res
// clang-format on

namespace plavis::experiment {
namespace {

namespace fs = std::filesystem;
using core::Json;
using testing::RunPlavis;
using testing::TempDir;

std::string PlavisBinary() {
  const char* bin = std::getenv("PLAVIS_BIN");
  return bin != nullptr ? bin : PLAVIS_BIN_PATH;
}

/// `plavis serve DIR --port 0` in a child process; the port and the admin token are read from
/// its start-up lines on stderr.
class ServeProcess {
 public:
  ServeProcess(const fs::path& dir, const fs::path& log) {
    pid_ = fork();
    if (pid_ == 0) {
      if (!std::freopen(log.c_str(), "w", stderr) || !std::freopen("/dev/null", "w", stdout))
        _exit(127);
      // A write past RLIMIT_FSIZE (the disk-full test) fails with EFBIG instead of killing.
      ::signal(SIGXFSZ, SIG_IGN);
      const std::string bin = PlavisBinary();
      execl(bin.c_str(), "plavis", "serve", dir.c_str(), "--port", "0", "--threads", "8",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    const std::regex listening(R"(listening on http://127\.0\.0\.1:(\d+)/)");
    const std::regex token(R"(admin token: ([0-9a-f]{32}))");
    for (int k = 0; k < 200 && (port_ == 0 || admin_.empty()); ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const std::string text = core::ReadFile(log);
      std::smatch m;
      if (std::regex_search(text, m, listening)) port_ = std::stoi(m[1]);
      if (std::regex_search(text, m, token)) admin_ = m[1];
    }
  }
  ~ServeProcess() {
    if (pid_ > 0) Signal(SIGKILL);
  }
  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  const std::string& admin() const { return admin_; }
  /// Sends a signal and waits for the child; returns its exit code (−signal when killed).
  int Signal(int sig) {
    kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string admin_;
};

httplib::Headers Bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

struct Answer {
  std::string session;
  int trial;
  std::string response;
  bool operator<(const Answer& o) const {
    return std::tie(session, trial, response) < std::tie(o.session, o.trial, o.response);
  }
};

const char* kLabels[] = {"b", "d", "g", "v", "z", "Z", "R", "l", "m", "n"};

/// Answers up to `count` trials (GET /api/next, then POST /api/responses) and records the
/// acknowledged ones. Returns at the first failed call (the server was killed).
void AnswerTrials(int port, const std::string& token, int count, std::vector<Answer>* acked,
                  std::atomic<int>* acked_count = nullptr) {
  httplib::Client c("127.0.0.1", port);
  c.set_connection_timeout(2);
  for (int k = 0; k < count; ++k) {
    auto next = c.Get("/api/next", Bearer(token));
    if (!next || next->status != 200) return;
    const Json n = Json::parse(next->body);
    if (n["done"] == true) return;
    Answer a{n["session"], n["trial"], kLabels[(acked->size() * 7) % 10]};
    const Json body = {{"session", a.session},
                       {"trial", a.trial},
                       {"response", a.response},
                       {"rt_ms", 700 + a.trial},
                       {"presented_at", "2026-12-13T16:40:00.000Z"},
                       {"answered_at", "2026-12-13T16:40:00.700Z"}};
    auto r = c.Post("/api/responses", Bearer(token), body.dump(), "application/json");
    if (!r || r->status != 200) return;
    acked->push_back(a);
    if (acked_count) ++*acked_count;
  }
}

/// The answers of the response log, per participant.
std::map<std::string, std::set<Answer>> LogAnswers(const std::string& tsv, int* rows,
                                                   int* practice_rows) {
  std::map<std::string, std::set<Answer>> out;
  std::istringstream in(tsv);
  std::string line;
  std::getline(in, line);  // header
  *rows = 0;
  *practice_rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, '\t')) f.push_back(field);
    // participant session block trial condition stimulus vowel audio video snr response
    // correct rt practice ...
    out[f[0]].insert(Answer{f[1], std::stoi(f[3]), f[10]});
    ++*rows;
    *practice_rows += f[13] == "1";
  }
  return out;
}

class ServeProcessTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = new TempDir;
    const auto r = RunPlavis("stimuli build --quick --quiet --out '" +
                             (shared_->path() / "stimuli").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete shared_;
    shared_ = nullptr;
  }
  static fs::path Set() { return shared_->path() / "stimuli"; }
  static TempDir* shared_;
};
TempDir* ServeProcessTest::shared_ = nullptr;

TEST_F(ServeProcessTest, InitWritesExperimentOneOverTheSet) {
  TempDir dir;
  auto r = RunPlavis("experiment init '" + (dir / "exp").string() + "' --stimuli '" +
                     Set().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ExperimentDesign d = ReadExperimentDesign(dir / "exp" / "experiment.json");
  EXPECT_EQ(d.name, "experiment-I");
  EXPECT_EQ(fs::weakly_canonical(dir / "exp" / d.stimulus_set), fs::weakly_canonical(Set()));
  EXPECT_EQ(d.sessions[2].pre_video, "crossfade-natural-plf.mp4");
  // The buttons show French letters, « j » for the code Z and « r » for R.
  ASSERT_EQ(d.responses.size(), 10u);
  EXPECT_EQ(d.responses[5].label + d.responses[5].text, "Zj");
  EXPECT_EQ(d.responses[6].label + d.responses[6].text, "Rr");
  // The quick set: a × {b, g} × {−6, +6} dB + McGurk at both SNRs = 6 stimuli per condition.
  const StimulusSet set = ReadStimulusSet(dir / "exp" / d.stimulus_set, "mp4");
  EXPECT_EQ(set.stimuli.size(), 18u);
  r = RunPlavis("experiment init '" + (dir / "exp").string() + "' --stimuli '" + Set().string() +
                "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exists already"), std::string::npos) << r.err;
  r = RunPlavis("experiment init '" + (dir / "x").string() + "' --stimuli '" +
                (dir / "nothing").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a stimulus set"), std::string::npos) << r.err;
  // A bad option leaves no folder behind (the design is checked before DIR is made).
  r = RunPlavis("experiment init '" + (dir / "y").string() + "' --stimuli '" + Set().string() +
                "' --order random");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'order': expected \"fixed\", \"latin_square\", \"williams\""),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "y"));
  r = RunPlavis("export '" + (dir / "exp").string() + "' --out '" + (dir / "l.tsv").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no store"), std::string::npos) << r.err;
}

/// The first mp4 stimulus of each condition of the set `from` (nil, natural, plf) and its
/// cross-fade, copied into `root` with a manifest of their own; `file_of` gets each condition's
/// file.
fs::path OneStimulusPerCondition(const fs::path& from, const fs::path& root,
                                 std::map<std::string, std::string>* file_of) {
  const Json manifest = Json::parse(core::ReadFile(from / "manifest.json"));
  Json files = Json::array();
  auto copy = [&](const std::string& file) {
    fs::create_directories((root / file).parent_path());
    fs::copy_file(from / file, root / file);
  };
  for (const Json& f : manifest["files"]) {
    const std::string condition = f["condition"];
    if (f["container"] != "mp4" || file_of->count(condition)) continue;
    (*file_of)[condition] = f["file"];
    copy(f["file"]);
    files.push_back(f);
  }
  copy(manifest["crossfade"]["mp4"]["file"]);
  core::WriteFileAtomically(
      root / "manifest.json",
      Json{{"files", files}, {"crossfade", {{"mp4", manifest["crossfade"]["mp4"]}}}}.dump());
  return root;
}

/// A trial of the plan written out by hand for the design of the test below: sessions nil,
/// natural, plf in a Latin square (participant k starts with session (k − 1) mod 3 and goes
/// round), each of 9 practice trials and 1 scored one, all showing the session's one stimulus.
struct HandTrial {
  std::string session;
  int trial;
  bool practice;
  std::string stimulus;
};
HandTrial HandPlan(int participant, int position,
                   const std::map<std::string, std::string>& file_of) {
  const char* sessions[] = {"nil", "natural", "plf"};
  const std::string session = sessions[(participant - 1 + position / 10) % 3];
  return {session, position % 10, position % 10 < 9, file_of.at(session)};
}

TEST_F(ServeProcessTest, SigkillLosesNoAcknowledgedResponseAndResumes) {
  TempDir dir;
  const fs::path exp = dir / "exp";
  // A design whose plans are known without drawing them: one stimulus per condition, so that
  // the shuffles have one order, and no rule against repeating it.
  std::map<std::string, std::string> file_of;  // condition → its stimulus
  const fs::path set = OneStimulusPerCondition(Set(), dir / "one-each", &file_of);
  ASSERT_EQ(file_of.size(), 3u);
  ASSERT_EQ(RunPlavis("experiment init '" + exp.string() + "' --stimuli '" + set.string() +
                      "' --order latin_square")
                .exit_code,
            0);
  Json design = Json::parse(core::ReadFile(exp / "experiment.json"));
  design["no_repeat_consecutive"] = false;
  for (Json& session : design["sessions"]) session["practice"] = 9;
  core::WriteFileAtomically(exp / "experiment.json", design.dump(2));
  const int total = 3 * (9 + 1);  // 3 sessions × (9 practice + 1 stimulus)

  std::map<std::string, std::string> tokens;  // participant → token
  std::map<std::string, std::vector<Answer>> acked;
  {
    ServeProcess first(exp, dir / "serve1.log");
    ASSERT_GT(first.port(), 0) << core::ReadFile(dir / "serve1.log");
    httplib::Client c("127.0.0.1", first.port());
    for (int k = 0; k < 3; ++k) {
      auto r = c.Post("/api/participants", R"({"language": "fr"})", "application/json");
      ASSERT_TRUE(r);
      ASSERT_EQ(r->status, 201) << r->body;
      const Json p = Json::parse(r->body);
      tokens[p["participant"]] = p["token"];
    }
    ASSERT_EQ(tokens.size(), 3u);
    AnswerTrials(first.port(), tokens["p0001"], 12, &acked["p0001"]);  // into session 2
    AnswerTrials(first.port(), tokens["p0002"], 5, &acked["p0002"]);
    ASSERT_EQ(acked["p0001"].size(), 12u);
    ASSERT_EQ(acked["p0002"].size(), 5u);
    // p0003 answers as fast as it can while the server is killed.
    std::atomic<int> count = 0;
    std::thread third(
        [&] { AnswerTrials(first.port(), tokens["p0003"], total, &acked["p0003"], &count); });
    while (count < 8) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_EQ(first.Signal(SIGKILL), -SIGKILL);
    third.join();
    ASSERT_GE(acked["p0003"].size(), 8u);
    ASSERT_LT(acked["p0003"].size(), static_cast<std::size_t>(total));  // killed mid-way
  }

  ServeProcess second(exp, dir / "serve2.log");
  ASSERT_GT(second.port(), 0) << core::ReadFile(dir / "serve2.log");
  httplib::Client c("127.0.0.1", second.port());
  auto exported = c.Get("/api/admin/export", Bearer(second.admin()));
  ASSERT_EQ(exported->status, 200);
  int rows = 0, practice_rows = 0;
  const auto logged = LogAnswers(exported->body, &rows, &practice_rows);
  for (const auto& [participant, answers] : acked) {
    for (const Answer& a : answers)
      EXPECT_TRUE(logged.at(participant).count(a))
          << participant << " " << a.session << "/" << a.trial << " acknowledged but lost";
    // At most the one request in flight at the kill was stored without its acknowledgement.
    const std::size_t stored = logged.at(participant).size();
    EXPECT_GE(stored, answers.size());
    EXPECT_LE(stored, answers.size() + 1);
    // The first server asked for the hand-written plan's trials in order, and the restarted
    // one resumes at the plan's trial after the stored answers.
    const int index = std::stoi(participant.substr(1));
    for (std::size_t k = 0; k < answers.size(); ++k) {
      const HandTrial planned = HandPlan(index, static_cast<int>(k), file_of);
      EXPECT_EQ(answers[k].session + "/" + std::to_string(answers[k].trial),
                planned.session + "/" + std::to_string(planned.trial))
          << participant << " answer " << k;
    }
    auto resumed =
        c.Post("/api/resume", Json{{"token", tokens[participant]}}.dump(), "application/json");
    ASSERT_EQ(resumed->status, 200);
    EXPECT_EQ(Json::parse(resumed->body)["progress"]["done"], stored);
    const Json next = Json::parse(c.Get("/api/next", Bearer(tokens[participant]))->body);
    const HandTrial expected = HandPlan(index, static_cast<int>(stored), file_of);
    EXPECT_EQ(next["session"], expected.session) << participant;
    EXPECT_EQ(next["trial"], expected.trial) << participant;
    EXPECT_EQ(next["practice"], expected.practice) << participant;
    EXPECT_EQ(next["stimulus"], expected.stimulus) << participant;
  }
  EXPECT_EQ(logged.at("p0001").size(), 12u);
  EXPECT_EQ(logged.at("p0002").size(), 5u);

  // p0001 finishes on the restarted server.
  std::vector<Answer> rest;
  AnswerTrials(second.port(), tokens["p0001"], total, &rest);
  EXPECT_EQ(rest.size(), static_cast<std::size_t>(total - 12));
  EXPECT_EQ(Json::parse(c.Get("/api/next", Bearer(tokens["p0001"]))->body)["done"], true);

  // `plavis export` beside the running server (WAL: readers do not block it) gives the same
  // log as the admin endpoint, and `plavis analyze log` reads it.
  auto r = RunPlavis("export '" + exp.string() + "' --out '" + (dir / "log.tsv").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string tsv = core::ReadFile(dir / "log.tsv");
  EXPECT_EQ(tsv, c.Get("/api/admin/export", Bearer(second.admin()))->body);
  // The analysis counts the participants with a scored answer: trial 9 of a session here.
  int scored = 0;
  for (const auto& [participant, answers] : LogAnswers(tsv, &rows, &practice_rows))
    scored +=
        std::any_of(answers.begin(), answers.end(), [](const Answer& a) { return a.trial == 9; });
  EXPECT_GE(scored, 1);  // p0001, who answered everything
  r = RunPlavis("analyze log '" + (dir / "log.tsv").string() + "' --out '" +
                (dir / "analysis").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json summary = Json::parse(core::ReadFile(dir / "analysis" / "summary.json"));
  EXPECT_EQ(summary["input"]["rows"], rows);
  EXPECT_EQ(summary["input"]["practice_excluded"], practice_rows);
  EXPECT_EQ(summary["input"]["participants"], scored);
  EXPECT_EQ(second.Signal(SIGTERM), 0);  // a clean stop
}

TEST_F(ServeProcessTest, ConcurrentAnswersAreDurableWhenAcknowledged) {
  // Group commit: twelve participants answer as fast as they can, each on its own
  // connection, so that answers share commits; the server is SIGKILLed while they go on. Every
  // answer acknowledged before the kill is in the store the restarted server reads.
  TempDir dir;
  const fs::path exp = dir / "exp";
  ASSERT_EQ(RunPlavis("experiment init '" + exp.string() + "' --stimuli '" + Set().string() + "'")
                .exit_code,
            0);
  constexpr int kParticipants = 12;
  const int total = 3 * (4 + 6);
  std::vector<std::string> tokens;
  std::vector<std::vector<Answer>> acked(kParticipants);
  {
    ServeProcess first(exp, dir / "serve1.log");
    ASSERT_GT(first.port(), 0) << core::ReadFile(dir / "serve1.log");
    httplib::Client c("127.0.0.1", first.port());
    for (int k = 0; k < kParticipants; ++k) {
      auto r = c.Post("/api/participants", "{}", "application/json");
      ASSERT_TRUE(r);
      ASSERT_EQ(r->status, 201) << r->body;
      tokens.push_back(Json::parse(r->body)["token"]);
    }
    std::atomic<int> count = 0;
    std::vector<std::thread> answering;
    for (int k = 0; k < kParticipants; ++k)
      answering.emplace_back(
          [&, k] { AnswerTrials(first.port(), tokens[k], total, &acked[k], &count); });
    // Killed right after the hundredth acknowledgement, a third of the way through.
    while (count < 100) std::this_thread::yield();
    EXPECT_EQ(first.Signal(SIGKILL), -SIGKILL);
    for (std::thread& t : answering) t.join();
  }
  std::size_t acknowledged = 0;
  for (const auto& a : acked) acknowledged += a.size();
  ASSERT_GE(acknowledged, 100u);
  ASSERT_LT(acknowledged, static_cast<std::size_t>(kParticipants * total));  // killed mid-way

  ServeProcess second(exp, dir / "serve2.log");
  ASSERT_GT(second.port(), 0) << core::ReadFile(dir / "serve2.log");
  httplib::Client c("127.0.0.1", second.port());
  int rows = 0, practice_rows = 0;
  const auto logged =
      LogAnswers(c.Get("/api/admin/export", Bearer(second.admin()))->body, &rows, &practice_rows);
  for (int k = 0; k < kParticipants; ++k) {
    const std::string id = core::Format("p%04d", k + 1);
    const std::set<Answer> stored = logged.count(id) ? logged.at(id) : std::set<Answer>();
    for (const Answer& a : acked[k])
      EXPECT_TRUE(stored.count(a))
          << id << " " << a.session << "/" << a.trial << " acknowledged but lost";
    // At most the one answer in flight at the kill was stored without its acknowledgement.
    EXPECT_GE(stored.size(), acked[k].size()) << id;
    EXPECT_LE(stored.size(), acked[k].size() + 1) << id;
  }
  std::fprintf(stderr, "group commit: %zu answers acknowledged before the kill, %d stored\n",
               acknowledged, rows);
}

/// Sets the largest file `pid` may write (RLIMIT_FSIZE, soft limit; prlimit(2) on a process of
/// the same user needs no privilege): files cannot grow past it, as on a full disk.
bool LimitFileSize(pid_t pid, rlim_t bytes) {
  rlimit limit{};
  if (prlimit(pid, RLIMIT_FSIZE, nullptr, &limit) != 0) return false;
  limit.rlim_cur = bytes;
  return prlimit(pid, RLIMIT_FSIZE, &limit, nullptr) == 0;
}

TEST_F(ServeProcessTest, DiskFullIs503AndNothingUnstoredIsAcknowledged) {
  // The disk fills while answers arrive, simulated without privileges: the server's files may
  // not grow (RLIMIT_FSIZE set from outside with prlimit), so SQLite's next write to the WAL
  // fails (EFBIG, as ENOSPC on a full disk) inside the answer's transaction.
  TempDir dir;
  const fs::path exp = dir / "exp";
  ASSERT_EQ(RunPlavis("experiment init '" + exp.string() + "' --stimuli '" + Set().string() + "'")
                .exit_code,
            0);
  std::vector<Answer> acked;
  std::string token;
  int unavailable = 0;
  {
    ServeProcess server(exp, dir / "serve1.log");
    ASSERT_GT(server.port(), 0) << core::ReadFile(dir / "serve1.log");
    httplib::Client c("127.0.0.1", server.port());
    auto created = c.Post("/api/participants", "{}", "application/json");
    ASSERT_EQ(created->status, 201);
    token = Json::parse(created->body)["token"];
    AnswerTrials(server.port(), token, 3, &acked);
    ASSERT_EQ(acked.size(), 3u);

    std::uintmax_t largest = 0;
    for (const char* f : {"store.sqlite", "store.sqlite-wal", "store.sqlite-shm"})
      if (fs::exists(exp / f)) largest = std::max(largest, fs::file_size(exp / f));
    ASSERT_TRUE(LimitFileSize(server.pid(), largest + 2 * 4096));
    // Answer on: the first answers may still fit, then every one is refused with 503.
    auto answer_next = [&]() -> int {
      const Json n = Json::parse(c.Get("/api/next", Bearer(token))->body);
      if (n["done"] == true) return 0;
      const Answer a{n["session"], n["trial"], kLabels[acked.size() % 10]};
      auto r =
          c.Post("/api/responses", Bearer(token),
                 Json{{"session", a.session}, {"trial", a.trial}, {"response", a.response}}.dump(),
                 "application/json");
      if (!r) return -1;
      if (r->status == 200) acked.push_back(a);
      if (r->status == 503) {
        EXPECT_TRUE(Json::parse(r->body).contains("error")) << r->body;
        EXPECT_EQ(r->get_header_value("Retry-After"), "5");
        if (unavailable == 0) std::fprintf(stderr, "disk full: %s\n", r->body.c_str());
      }
      return r->status;
    };
    int consecutive = 0;
    for (int k = 0; k < 40 && consecutive < 3; ++k) {
      const int status = answer_next();
      ASSERT_TRUE(status == 200 || status == 503) << status;
      consecutive = status == 503 ? consecutive + 1 : 0;
      unavailable += status == 503;
    }
    EXPECT_EQ(consecutive, 3) << "the store never ran out of space";
    // What was acknowledged is stored, and nothing that was refused (read while still full).
    auto during = c.Get("/api/progress", Bearer(token));
    ASSERT_EQ(during->status, 200);
    EXPECT_EQ(Json::parse(during->body)["done"], acked.size());

    // Space returns: the same server stores again.
    ASSERT_TRUE(LimitFileSize(server.pid(), RLIM_INFINITY));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(answer_next(), 200);
    EXPECT_EQ(server.Signal(SIGKILL), -SIGKILL);
  }
  EXPECT_GE(unavailable, 3);
  EXPECT_NE(core::ReadFile(dir / "serve1.log").find("store unavailable"), std::string::npos);
  // After a kill and a restart, the log holds exactly the acknowledged answers.
  ServeProcess second(exp, dir / "serve2.log");
  ASSERT_GT(second.port(), 0) << core::ReadFile(dir / "serve2.log");
  httplib::Client c("127.0.0.1", second.port());
  int rows = 0, practice_rows = 0;
  const auto logged =
      LogAnswers(c.Get("/api/admin/export", Bearer(second.admin()))->body, &rows, &practice_rows);
  EXPECT_EQ(rows, static_cast<int>(acked.size()));
  for (const Answer& a : acked)
    EXPECT_TRUE(logged.at("p0001").count(a)) << a.session << "/" << a.trial << " lost";
}

}  // namespace
}  // namespace plavis::experiment
