#include "experiment/server/server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <poll.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <utility>

// test_util.h brings Eigen, which must come before httplib.h: httplib includes <resolv.h>,
// whose macro _res would rename a parameter of Eigen's templates.
#include "core/atomic_output.h"
#include "core/error.h"
#include "tests/experiment/running_server.h"
#include "tests/experiment/small_experiment.h"
#include "tests/test_util.h"
// clang-format off
#include <httplib.h>
// clang-format on

namespace plavis::experiment {
namespace {

using core::Json;
using testing::TempDir;
using testing::WriteText;

using testing::FakeStimulusBytes;
using testing::WriteSmallExperiment;

/// The shared fixture, with the httplib client these tests use.
class Running : public testing::RunningServer {
 public:
  using RunningServer::RunningServer;
  /// The small experiment (WriteSmallExperiment) written into `dir` and served with `options`
  /// (by default with 4 workers): the set-up of most tests here.
  explicit Running(const TempDir& dir, ServerOptions options = {.threads = 4})
      : RunningServer(Written(dir), std::move(options)) {}
  httplib::Client Client() const { return httplib::Client("127.0.0.1", port()); }

 private:
  static std::filesystem::path Written(const TempDir& dir) {
    WriteSmallExperiment(dir.path());
    return dir.path();
  }
};

httplib::Headers Bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

Json Body(const httplib::Result& r) { return Json::parse(r->body); }

Json Answer(const std::string& session, int trial, const std::string& response) {
  return {{"session", session},
          {"trial", trial},
          {"response", response},
          {"rt_ms", 812.4},
          {"rt_first_frame_ms", 1630.2},
          {"presented_at", "2026-12-13T16:40:00.123Z"},
          {"answered_at", "2026-12-13T16:40:01.753Z"}};
}

httplib::Result Submit(httplib::Client& c, const std::string& token, const Json& body) {
  return c.Post("/api/responses", Bearer(token), body.dump(), "application/json");
}

TEST(ExperimentServer, ParticipantRunsThroughTheApi) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();

  auto created = c.Post("/api/participants", R"({"language": "fr"})", "application/json");
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const Json p = Body(created);
  EXPECT_EQ(p["participant"], "p0001");
  EXPECT_EQ(p["language"], "fr");
  const std::string token = p["token"];
  EXPECT_EQ(token.size(), 32u);
  ASSERT_EQ(p["responses"].size(), 10u);
  // The button /Z/ shows the letter j (ExperimentOneJson), and so does /api/design's.
  const Json z = {{"label", "Z"}, {"key", "j"}, {"text", "j"}};
  EXPECT_EQ(p["responses"][5], z);
  EXPECT_EQ(Body(c.Get("/api/design"))["responses"][5], z);

  const std::vector<StoredTrial> plan = run.server().store().Plan("p0001");
  ASSERT_EQ(plan.size(), 2u + 3u + 3u);  // 2 practice + 3 nil, then 3 natural

  auto next = c.Get("/api/next", Bearer(token));
  ASSERT_EQ(next->status, 200) << next->body;
  Json n = Body(next);
  EXPECT_EQ(n["done"], false);
  EXPECT_EQ(n["session"], "nil");
  EXPECT_EQ(n["session_index"], 0);
  EXPECT_EQ(n["trial"], 0);
  EXPECT_EQ(n["practice"], true);
  EXPECT_EQ(n["stimulus"], plan[0].stimulus.file);
  EXPECT_EQ(n["stimulus_url"], "/stimuli/" + plan[0].stimulus.file);
  ASSERT_EQ(n["preload"].size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(n["preload"][k], "/stimuli/" + plan[k + 1].stimulus.file);
  EXPECT_EQ(n["session_start"]["instructions"], "Écoutez");
  EXPECT_TRUE(n["session_start"]["pre_video"].is_null());
  EXPECT_EQ(n["break"], false);
  EXPECT_EQ(n["progress"], (Json{{"done", 0}, {"total", 8}}));

  // The log keeps the code: the text a button shows ("j") is no response.
  EXPECT_EQ(Submit(c, token, Answer("nil", 0, "j"))->status, 400);
  auto first = Submit(c, token, Answer("nil", 0, "b"));
  ASSERT_EQ(first->status, 200) << first->body;
  EXPECT_EQ(Body(first), (Json{{"stored", true}, {"duplicate", false}}));
  auto again = Submit(c, token, Answer("nil", 0, "b"));
  ASSERT_EQ(again->status, 200);
  EXPECT_EQ(Body(again), (Json{{"stored", true}, {"duplicate", true}}));
  auto other = Submit(c, token, Answer("nil", 0, "d"));
  EXPECT_EQ(other->status, 409);
  EXPECT_TRUE(Body(other).contains("error"));
  EXPECT_EQ(run.server().store().ResponseCount(), 1);

  n = Body(c.Get("/api/next", Bearer(token)));
  EXPECT_EQ(n["trial"], 1);
  EXPECT_TRUE(n["session_start"].is_null());
  // Answer the rest of nil (trials 1 … 4): the 4th answer brings the break, then natural
  // starts with its pre-video and warning.
  for (int t = 1; t <= 4; ++t) ASSERT_EQ(Submit(c, token, Answer("nil", t, "m"))->status, 200);
  n = Body(c.Get("/api/next", Bearer(token)));
  EXPECT_EQ(n["session"], "natural");
  EXPECT_EQ(n["session_index"], 1);
  EXPECT_EQ(n["session_start"]["pre_video"], "/stimuli/crossfade.mp4");
  EXPECT_EQ(n["session_start"]["warning"], "Attention");
  EXPECT_TRUE(n["session_start"]["instructions"].is_null());
  EXPECT_EQ(n["break"], false);  // a session start, not a break
  ASSERT_EQ(Submit(c, token, Answer("natural", 0, "g"))->status, 200);
  ASSERT_EQ(Submit(c, token, Answer("natural", 1, "g"))->status, 200);
  ASSERT_EQ(Submit(c, token, Answer("natural", 2, "g"))->status, 200);
  n = Body(c.Get("/api/next", Bearer(token)));
  EXPECT_EQ(n, (Json{{"done", true}, {"progress", {{"done", 8}, {"total", 8}}}}));

  // Resume from "another browser": the same participant and the progress.
  auto resumed = c.Post("/api/resume", Json{{"token", token}}.dump(), "application/json");
  ASSERT_EQ(resumed->status, 200);
  EXPECT_EQ(Body(resumed)["participant"], "p0001");
  EXPECT_EQ(Body(resumed)["progress"]["done"], 8);
}

TEST(ExperimentServer, BreakEveryNTrials) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string token = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  for (int t = 0; t < 4; ++t) {
    EXPECT_EQ(Body(c.Get("/api/next", Bearer(token)))["break"], false) << t;
    ASSERT_EQ(Submit(c, token, Answer("nil", t, "b"))->status, 200);
  }
  EXPECT_EQ(Body(c.Get("/api/next", Bearer(token)))["break"], true);  // 4 answered, break_every 4
  auto progress = Body(c.Get("/api/progress", Bearer(token)));
  EXPECT_EQ(progress, (Json{{"done", 4}, {"total", 8}, {"session", "nil"}}));
}

TEST(ExperimentServer, BreakBetweenBlocks) {
  // nil: 2 practice + 3 scored trials in 3 blocks, so trials 0-4 are in blocks 0 0 0 1 2
  // (scored trial u of 3 in block ⌊3u / 3⌋): breaks before trials 3 and 4 only; the next
  // session starts with its own screen.
  TempDir dir;
  WriteSmallExperiment(dir.path());
  Json d = Json::parse(core::ReadFile(dir / "experiment.json"));
  d["break_every"] = 0;
  d["sessions"][0]["blocks"] = 3;
  WriteText(dir / "experiment.json", d.dump(2));
  Running run(dir.path());
  httplib::Client c = run.Client();
  const std::string token = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  const bool expected[] = {false, false, false, true, true};
  for (int t = 0; t < 5; ++t) {
    EXPECT_EQ(Body(c.Get("/api/next", Bearer(token)))["break"], expected[t]) << t;
    ASSERT_EQ(Submit(c, token, Answer("nil", t, "b"))->status, 200);
  }
  const Json n = Body(c.Get("/api/next", Bearer(token)));
  EXPECT_EQ(n["session"], "natural");
  EXPECT_EQ(n["session_index"], 1);
  EXPECT_EQ(n["break"], false);
}

TEST(ExperimentServer, BadRequestsAre4xxAndStoreNothing) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string token = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  auto status = [&](const std::string& body) {
    auto r = c.Post("/api/responses", Bearer(token), body, "application/json");
    EXPECT_TRUE(Json::parse(r->body).contains("error")) << r->body;
    return r->status;
  };
  EXPECT_EQ(status("{\"session\": \"nil\", "), 400);      // malformed JSON
  EXPECT_EQ(status("[1, 2]"), 400);                       // not an object
  EXPECT_EQ(status(Answer("plf", 0, "b").dump()), 400);   // unknown session
  EXPECT_EQ(status(Answer("nil", 99, "b").dump()), 400);  // unknown trial
  EXPECT_EQ(status(Answer("nil", 0, "x").dump()), 400);   // not a button label
  EXPECT_EQ(status(Answer("nil", 1, "b").dump()), 400);   // not the current trial
  Json bad_time = Answer("nil", 0, "b");
  bad_time["presented_at"] = "yesterday\tnoon";
  EXPECT_EQ(status(bad_time.dump()), 400);
  Json bad_trial = Answer("nil", 0, "b");
  bad_trial["trial"] = 0.5;
  EXPECT_EQ(status(bad_trial.dump()), 400);
  Json bad_rt = Answer("nil", 0, "b");
  bad_rt["rt_ms"] = "fast";
  EXPECT_EQ(status(bad_rt.dump()), 400);
  EXPECT_EQ(run.server().store().ResponseCount(), 0);
  // An unknown language, bad JSON for a new participant.
  EXPECT_EQ(c.Post("/api/participants", R"({"language": "xx"})", "application/json")->status, 400);
  EXPECT_EQ(c.Post("/api/participants", "{", "application/json")->status, 400);
  EXPECT_EQ(c.Get("/api/strings?language=xx")->status, 400);
  EXPECT_EQ(Body(c.Get("/api/strings?language=fr"))["warning_plf"], "Attention");
  EXPECT_EQ(run.server().store().Participants().size(), 1u);
  // The server still answers.
  EXPECT_EQ(c.Get("/api/next", Bearer(token))->status, 200);
}

TEST(ExperimentServer, TokensAreChecked) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string a = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  const std::string b = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  EXPECT_NE(a, b);
  EXPECT_EQ(c.Get("/api/next")->status, 401);
  EXPECT_EQ(c.Get("/api/next", Bearer("0123456789abcdef0123456789abcdef"))->status, 401);
  EXPECT_EQ(c.Get("/api/next", {{"Authorization", a}})->status, 401);  // no "Bearer "
  EXPECT_EQ(Submit(c, "nope", Answer("nil", 0, "b"))->status, 401);
  EXPECT_EQ(c.Post("/api/events", R"({"kind": "play"})", "application/json")->status, 401);
  EXPECT_EQ(c.Post("/api/resume", R"({"token": "nope"})", "application/json")->status, 401);
  // Admin endpoints need the admin token, not a participant's.
  EXPECT_EQ(c.Get("/api/admin/status")->status, 401);
  EXPECT_EQ(c.Get("/api/admin/export", Bearer(a))->status, 401);
  const std::string admin = run.server().admin_token();
  EXPECT_EQ(admin.size(), 32u);
  // One participant's answer does not touch another's data.
  ASSERT_EQ(Submit(c, a, Answer("nil", 0, "b"))->status, 200);
  EXPECT_EQ(Body(c.Get("/api/progress", Bearer(b)))["done"], 0);
  EXPECT_EQ(
      c.Post("/api/events", Bearer(b), R"({"kind": "stall", "detail": "2 s"})", "application/json")
          ->status,
      204);
  auto st = c.Get("/api/admin/status", Bearer(admin));
  ASSERT_EQ(st->status, 200);
  const Json status = Body(st);
  EXPECT_EQ(status["participants"], 2);
  EXPECT_EQ(status["responses"], 1);
  EXPECT_EQ(status["events"], 1);
  EXPECT_EQ(status["per_participant"][0]["done"], 1);
  EXPECT_EQ(status["per_participant"][1]["done"], 0);
  auto ex = c.Get("/api/admin/export", Bearer(admin));
  ASSERT_EQ(ex->status, 200);
  EXPECT_EQ(ex->get_header_value("Content-Type"), "text/tab-separated-values; charset=utf-8");
  EXPECT_EQ(ex->body, run.server().store().ExportTsv());
  EXPECT_EQ(std::count(ex->body.begin(), ex->body.end(), '\n'), 2);  // header + 1 response
}

TEST(ExperimentServer, BodiesOver16KiBGet413) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string token = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  Json big = Answer("nil", 0, "b");
  big["padding"] = std::string(16 * 1024, 'x');
  auto r = Submit(c, token, big);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_TRUE(Json::parse(r->body).contains("error")) << r->body;
  EXPECT_EQ(run.server().store().ResponseCount(), 0);
  // Just under the limit is parsed (and the unknown key ignored).
  Json fits = Answer("nil", 0, "b");
  fits["padding"] = std::string(15 * 1024, 'x');
  EXPECT_EQ(Submit(c, token, fits)->status, 200);
}

TEST(ExperimentServer, StimuliWithMimeAndRange) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  auto whole = c.Get("/stimuli/nil/nil_aba.mp4");
  ASSERT_EQ(whole->status, 200);
  EXPECT_EQ(whole->get_header_value("Content-Type"), "video/mp4");
  EXPECT_EQ(whole->body, FakeStimulusBytes(1000));
  auto part = c.Get("/stimuli/nil/nil_aba.mp4", {{"Range", "bytes=26-35"}});
  ASSERT_EQ(part->status, 206);
  EXPECT_EQ(part->body, "ABCDEFGHIJ");  // bytes 26 … 35: 'A' + (26 … 35) mod 26
  EXPECT_EQ(part->get_header_value("Content-Range"), "bytes 26-35/1000");
  auto tail = c.Get("/stimuli/nil/nil_aba.mp4", {{"Range", "bytes=990-"}});
  ASSERT_EQ(tail->status, 206);
  EXPECT_EQ(tail->body, FakeStimulusBytes(1000).substr(990));
  auto overlong = c.Get("/stimuli/nil/nil_aba.mp4", {{"Range", "bytes=995-2000"}});
  ASSERT_TRUE(overlong);
  ASSERT_EQ(overlong->status, 206);    // RFC 7233 2.1: the end is clamped to the last byte
  EXPECT_EQ(overlong->body, "HIJKL");  // bytes 995 … 999: 'A' + (995 … 999) mod 26 = H … L
  EXPECT_EQ(overlong->get_header_value("Content-Range"), "bytes 995-999/1000");
  auto beyond = c.Get("/stimuli/nil/nil_aba.mp4", {{"Range", "bytes=2000-3000"}});
  ASSERT_TRUE(beyond);
  EXPECT_EQ(beyond->status, 416);
  EXPECT_TRUE(Json::parse(beyond->body).contains("error")) << beyond->body;
  EXPECT_EQ(MimeTypeOf("a/b.webm"), "video/webm");
  EXPECT_EQ(MimeTypeOf("a/b.WAV"), "audio/wav");
}

TEST(ExperimentServer, PathsLeavingTheSetAre404) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  for (const std::string path :
       {"/stimuli/../experiment.json", "/stimuli/nil/../../secret.txt",
        "/stimuli/%2e%2e/secret.txt", "/stimuli/nil/link.mp4", "/stimuli//etc/passwd",
        "/stimuli/nil/missing.mp4", "/stimuli/nil", "/static/../experiment.json", "/nothing",
        "/stimuli/%FF%FE.mp4", "/%C3%28", "/api/%FF"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_TRUE(Json::parse(r->body).contains("error")) << path << ": " << r->body;
  }
  EXPECT_FALSE(ResolveInside(dir.path() / "stimuli", "nil/link.mp4"));
  EXPECT_TRUE(ResolveInside(dir.path() / "stimuli", "nil/nil_aba.mp4"));
  EXPECT_FALSE(ResolveInside(dir.path() / "stimuli", "nil/./nil_aba.mp4"));
}

TEST(ExperimentServer, PortInUseIsAnInputError) {
  TempDir dir;
  Running run(dir);
  const int port = run.port();
  // Another experiment folder (the same one is refused earlier, for its lock).
  TempDir other;
  WriteSmallExperiment(other.path());
  const auto r =
      testing::RunPlavis("serve '" + other.path().string() + "' --port " + std::to_string(port));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot listen on 127.0.0.1:" + std::to_string(port)), std::string::npos)
      << r.err;
  EXPECT_EQ(run.Client().Get("/api/config")->status, 200);  // the first server is unharmed
}

TEST(ExperimentServer, SimultaneousDoubleSubmitsAreStoredOnce) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string token = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  std::atomic<int> fresh = 0, duplicates = 0, others = 0;
  std::vector<std::thread> clicks;
  for (int k = 0; k < 8; ++k) {
    clicks.emplace_back([&] {
      httplib::Client own = run.Client();
      auto r = Submit(own, token, Answer("nil", 0, "b"));
      if (r && r->status == 200)
        ++(Body(r)["duplicate"] == true ? duplicates : fresh);
      else
        ++others;
    });
  }
  for (auto& t : clicks) t.join();
  EXPECT_EQ(fresh, 1);
  EXPECT_EQ(duplicates, 7);
  EXPECT_EQ(others, 0);
  EXPECT_EQ(run.server().store().ResponseCount(), 1);
}

TEST(ExperimentServer, GarbageOnTheSocketDoesNotStopTheServer) {
  TempDir dir;
  Running run(dir);
  const std::vector<std::string> garbage = {
      "\x00\x01\x02\xff\r\n\r\n",
      "GET\r\n\r\n",
      "GET /api/next HTTP/9.9\r\n\r\n",
      "POST /api/responses HTTP/1.1\r\nContent-Length: -5\r\n\r\n",
      "POST /api/responses HTTP/1.1\r\nContent-Length: 99999999999999999999\r\n\r\n",
      "POST /api/responses HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n",
      "GET /" + std::string(20000, 'a') + " HTTP/1.1\r\n\r\n",
      "GET / HTTP/1.1\r\nX: " + std::string(20000, 'b') + "\r\n\r\n",
      "GET /stimuli/nil/nil_aba.mp4 HTTP/1.1\r\nRange: bytes=-0\r\n\r\n",
      "GET /stimuli/nil/nil_aba.mp4 HTTP/1.1\r\nRange: bytes=999999999999999999999-\r\n\r\n"};
  for (const std::string& bytes : garbage) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(run.port()));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    EXPECT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(bytes.size()));
    ::shutdown(fd, SHUT_WR);
    char buffer[4096];
    while (::recv(fd, buffer, sizeof buffer, 0) > 0) {
    }
    ::close(fd);
  }
  auto r = run.Client().Get("/api/config");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

// ---- hostile and careless clients, over raw sockets --------------------------------

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A raw TCP connection to the server, for requests httplib's client would not send (chunked
/// bodies written by hand, lying lengths, slow clients).
class RawConnection {
 public:
  explicit RawConnection(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ =
        fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  }
  ~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  bool connected() const { return connected_; }
  /// Sends all of `bytes`; false once the server has closed or reset the connection.
  bool Send(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }
  /// What the server sends until it closes the connection, or until `timeout`.
  std::string ReadUntilClosed(double timeout_s = 10) {
    std::string out;
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    char buffer[4096];
    while (Clock::now() < until) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) {
        closed_ = true;
        break;
      }
      out.append(buffer, static_cast<std::size_t>(n));
    }
    return out;
  }
  /// Whether the last ReadUntilClosed saw the server close.
  bool closed() const { return closed_; }
  /// One whole response (head and Content-Length body) on a connection left open, or what
  /// arrived before `timeout` or the server's close (closed() then says which).
  std::string ReadResponse(double timeout_s = 10) {
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    char buffer[4096];
    for (;;) {
      const std::size_t head = pending_.find("\r\n\r\n");
      if (head != std::string::npos) {
        const std::size_t at = pending_.find("Content-Length: ");
        const std::size_t length =
            at != std::string::npos && at < head ? std::stoul(pending_.substr(at + 16)) : 0;
        if (pending_.size() >= head + 4 + length) {
          std::string out = pending_.substr(0, head + 4 + length);
          pending_.erase(0, out.size());
          return out;
        }
      }
      if (Clock::now() >= until) break;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) {
        closed_ = true;
        break;
      }
      pending_.append(buffer, static_cast<std::size_t>(n));
    }
    return std::exchange(pending_, std::string());
  }

 private:
  int fd_;
  bool connected_ = false;
  bool closed_ = false;
  std::string pending_;  // read past the last whole response
};

/// The status code of a raw HTTP response ("HTTP/1.1 413 ..." → 413), or 0.
int StatusOf(const std::string& response) {
  if (response.compare(0, 9, "HTTP/1.1 ") != 0 || response.size() < 12) return 0;
  return std::stoi(response.substr(9, 3));
}

/// The JSON body of a raw HTTP response (after the blank line), or null.
Json BodyOf(const std::string& response) {
  const std::size_t start = response.find("\r\n\r\n");
  if (start == std::string::npos) return nullptr;
  return Json::parse(response.substr(start + 4), nullptr, false);
}

/// `body` in the chunked transfer coding, in chunks of `size` bytes.
std::string Chunked(const std::string& body, std::size_t size) {
  std::string out;
  for (std::size_t at = 0; at < body.size(); at += size) {
    const std::string chunk = body.substr(at, size);
    char hex[32];
    std::snprintf(hex, sizeof hex, "%zx\r\n", chunk.size());
    out += hex + chunk + "\r\n";
  }
  return out + "0\r\n\r\n";
}

std::string ChunkedPost(const std::string& path, const std::string& token,
                        const std::string& chunked_body) {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + token +
         "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\nConnection: "
         "close\r\n\r\n" +
         chunked_body;
}

TEST(ExperimentServerHardening, ChunkedBodiesAreLimitedTo16KiB) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string token = Body(c.Post("/api/participants", "{}", "application/json"))["token"];

  // The issue's probe: a 17,073-byte answer, chunked, was stored. Now 413, nothing stored.
  Json big = Answer("nil", 0, "b");
  big["padding"] = std::string(17073 - Answer("nil", 0, "b").dump().size() - 13, 'x');
  ASSERT_EQ(big.dump().size(), 17073u);
  RawConnection over(run.port());
  ASSERT_TRUE(over.connected());
  over.Send(ChunkedPost("/api/responses", token, Chunked(big.dump(), 4096)));
  const std::string refused = over.ReadUntilClosed();
  EXPECT_EQ(StatusOf(refused), 413) << refused;
  EXPECT_TRUE(BodyOf(refused).contains("error")) << refused;
  EXPECT_EQ(run.server().store().ResponseCount(), 0);

  // A chunked answer within the limit is read and stored (chunked stays a legal framing).
  RawConnection fits(run.port());
  fits.Send(ChunkedPost("/api/responses", token, Chunked(Answer("nil", 0, "b").dump(), 50)));
  const std::string stored = fits.ReadUntilClosed();
  EXPECT_EQ(StatusOf(stored), 200) << stored;
  EXPECT_EQ(BodyOf(stored), (Json{{"stored", true}, {"duplicate", false}}));
  EXPECT_EQ(run.server().store().ResponseCount(), 1);

  // Broken chunk framing is 400, not a hang or a 500.
  RawConnection broken(run.port());
  broken.Send(ChunkedPost("/api/responses", token, "zz\r\n{}\r\n0\r\n\r\n"));
  EXPECT_EQ(StatusOf(broken.ReadUntilClosed()), 400);

  // The issue's 20 MB chunked POST /api/resume was read whole: now the server stops reading at
  // the limit, answers 413 and closes, so the client cannot even send it all (what it sent is
  // what the kernel buffers hold: 128 KiB receive window + at most 4 MiB of send buffer here).
  RawConnection huge(run.port());
  const std::size_t total = 20u << 20;
  std::atomic<std::size_t> sent = 0;
  std::thread sender([&] {
    const std::string head =
        "POST /api/resume HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n";
    if (!huge.Send(head)) return;
    const std::string chunk = Chunked(std::string(64 * 1024, 'y'), 64 * 1024);
    const std::string one = chunk.substr(0, chunk.size() - 5);  // without the last-chunk
    while (sent < total && huge.Send(one)) sent += 64 * 1024;
  });
  const std::string answer = huge.ReadUntilClosed();
  sender.join();
  EXPECT_EQ(StatusOf(answer), 413) << answer.substr(0, 200);
  EXPECT_LT(sent, total / 2) << "the server read the whole body";
  EXPECT_EQ(c.Get("/api/config")->status, 200);  // and goes on
}

TEST(ExperimentServerHardening, AnnouncedLengthOverTheLimitIs413AtOnce) {
  TempDir dir;
  Running run(dir);
  // The issue's probe: "Content-Length: 100000000" and a short body held a worker for the whole
  // read timeout (5 s) before the 413. It is refused on the headers, and the connection closed.
  RawConnection lying(run.port());
  const auto t0 = Clock::now();
  lying.Send(
      "POST /api/responses HTTP/1.1\r\nHost: x\r\nContent-Length: 100000000\r\n\r\n{\"a\": 1}");
  const std::string r = lying.ReadUntilClosed();
  const double seconds = SecondsSince(t0);
  EXPECT_EQ(StatusOf(r), 413) << r;
  EXPECT_NE(BodyOf(r)["error"].get<std::string>().find("100000000"), std::string::npos) << r;
  EXPECT_TRUE(lying.closed());
  EXPECT_LT(seconds, 1.0);  // the server's linger is 0.2 s; the read timeout it used to wait 5 s
  // Framings that disagree or are unknown, and methods that are not served, are refused
  // without reading a body either.
  const std::pair<std::string, int> probes[] = {
      {"POST /api/events HTTP/1.1\r\nContent-Length: 5\r\nTransfer-Encoding: chunked\r\n\r\n", 400},
      {"POST /api/events HTTP/1.1\r\nTransfer-Encoding: gzip\r\n\r\n", 501},
      {"POST /api/events HTTP/1.1\r\nContent-Length: 12abc\r\n\r\n", 400},
      {"PUT /api/responses HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n", 405},
      {"DELETE /api/responses HTTP/1.1\r\nContent-Length: 3\r\n\r\nabc", 405},
      {"POST /nowhere HTTP/1.1\r\nContent-Length: 2\r\n\r\n{}", 404}};
  for (const auto& [request, status] : probes) {
    RawConnection probe(run.port());
    probe.Send(request);
    const std::string answer = probe.ReadUntilClosed();
    EXPECT_EQ(StatusOf(answer), status) << request << "\n" << answer;
    EXPECT_TRUE(BodyOf(answer).contains("error")) << answer;
  }
  // "Expect: 100-continue" with a length over the limit: 413 instead of "100 Continue", so
  // the client never sends the body.
  RawConnection expecting(run.port());
  expecting.Send(
      "POST /api/responses HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\nExpect: "
      "100-continue\r\n\r\n");
  EXPECT_EQ(StatusOf(expecting.ReadUntilClosed()), 413);
  // 200 headers of 1,000 bytes, each within httplib's 8 KiB a line, pass the request's budget
  // (64 KiB of head + 2 x 16 KiB of body + 4 KiB = 100 KiB): the request is cut (400) instead
  // of being read into memory line after line.
  std::string many = "GET /api/config HTTP/1.1\r\nHost: x\r\n";
  for (int k = 0; k < 200; ++k)
    many += "X-" + std::to_string(k) + ": " + std::string(1000, 'h') + "\r\n";
  RawConnection flood(run.port());
  flood.Send(many + "\r\n");
  EXPECT_EQ(StatusOf(flood.ReadUntilClosed()), 400);
  // A POST with no length at all has an empty body (and is not read until the client closes).
  RawConnection bare(run.port());
  const auto t1 = Clock::now();
  bare.Send("POST /api/participants HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  const std::string created = bare.ReadUntilClosed();
  EXPECT_EQ(StatusOf(created), 201) << created;
  EXPECT_LT(SecondsSince(t1), 1.0);
}

TEST(ExperimentServerHardening, SlowClientsDoNotDelayOthersBeyondTheRequestTimeout) {
  TempDir dir;
  Running run(dir, {.request_timeout_ms = 1000, .threads = 2});
  // Four slowloris clients (twice the workers) start a request and send one header byte
  // every 100 ms for 8 s: with httplib's per-read timeout (5 s) they would hold both workers
  // for as long as they go on.
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int k = 0; k < 4; ++k) {
    slow.push_back(std::make_unique<RawConnection>(run.port()));
    ASSERT_TRUE(slow.back()->connected());
    slow.back()->Send("POST /api/responses HTTP/1.1\r\nHost: x\r\n");
  }
  std::atomic<bool> stop = false;
  std::atomic<int> cut = 0;
  std::thread dribbler([&] {
    std::vector<bool> alive(slow.size(), true);
    for (int tick = 0; tick < 80 && !stop; ++tick) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      for (std::size_t k = 0; k < slow.size(); ++k)
        if (alive[k] && !slow[k]->Send(tick % 2 ? "\r\n" : "X: 1")) {
          alive[k] = false;
          ++cut;
        }
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(150));  // all four accepted first
  const auto t0 = Clock::now();
  httplib::Client c = run.Client();
  c.set_read_timeout(20);
  auto r = c.Get("/api/config");
  const double waited = SecondsSince(t0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  // The stated bound: a request waits at most one request_timeout (1 s here) for the workers
  // that slow clients hold, plus 1 s of margin on a loaded 2-core machine (without the bound
  // it waited as long as the slow clients went on: 8 s, then httplib's 5 s read timeout).
  EXPECT_LT(waited, 2.0) << "a slowloris held the workers";
  // The slow clients were cut off by the server within their own deadline.
  for (auto& s : slow) {
    s->ReadUntilClosed(3.0);
    EXPECT_TRUE(s->closed());
  }
  stop = true;
  dribbler.join();
  std::fprintf(stderr, "slowloris: a request with 4 slow clients on 2 workers waited %.3f s\n",
               waited);
}

TEST(ExperimentServerHardening, PipelinedRequestsOnOneConnectionAreAllAnswered) {
  TempDir dir;
  Running run(dir);
  RawConnection k(run.port());
  k.Send(
      "GET /api/config HTTP/1.1\r\nHost: x\r\n\r\nPOST /api/participants HTTP/1.1\r\n"
      "Host: x\r\nContent-Length: 2\r\n\r\n{}GET /api/design HTTP/1.1\r\nHost: x\r\n"
      "Connection: close\r\n\r\n");
  const std::string all = k.ReadUntilClosed();
  std::vector<int> statuses;
  for (std::size_t at = all.find("HTTP/1.1 "); at != std::string::npos;
       at = all.find("HTTP/1.1 ", at + 1))
    statuses.push_back(std::stoi(all.substr(at + 9, 3)));
  EXPECT_EQ(statuses, (std::vector<int>{200, 201, 200})) << all;
}

TEST(ExperimentServerHardening, JsonErrorsOfAnyKindAre400) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string token = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  const std::string answer = Answer("nil", 0, "b").dump();
  auto replaced = [&](const std::string& key, const std::string& raw) {
    // The answer with one value written as raw JSON text (1e999 cannot be built as a Json).
    Json a = Answer("nil", 0, "b");
    a[key] = "@@";
    std::string text = a.dump();
    text.replace(text.find("\"@@\""), 4, raw);
    return text;
  };
  const std::pair<std::string, std::string> bodies[] = {
      {"/api/responses", replaced("rt_ms", "1e999")},
      {"/api/responses", replaced("rt_first_frame_ms", "-1e999")},
      {"/api/responses", replaced("trial", "1e999")},
      {"/api/responses", replaced("trial", "18446744073709551616")},
      {"/api/responses", replaced("trial", "18446744073709551615")},
      {"/api/responses", replaced("trial", "1e300")},
      {"/api/responses", answer.substr(0, answer.size() - 1) + ", \"x\": \"\\ud800\"}"},
      {"/api/responses", "{\"session\": \"nil\xff\"}"},
      {"/api/participants", R"({"language": 1e999})"},
      {"/api/participants", R"({"simulated": 1e999})"},
      {"/api/resume", R"({"token": 1e999})"},
      {"/api/events", R"({"kind": "stall", "detail": 1e999})"},
      {"/api/events", R"({"kind": "stall", "at": 1e999})"}};
  for (const auto& [path, body] : bodies) {
    auto r = c.Post(path, Bearer(token), body, "application/json");
    ASSERT_TRUE(r) << path << " " << body;
    EXPECT_EQ(r->status, 400) << path << " " << body << ": " << r->body;
    EXPECT_TRUE(Json::parse(r->body).contains("error")) << r->body;
  }
  EXPECT_EQ(run.server().store().ResponseCount(), 0);
  EXPECT_EQ(run.server().store().EventCount(), 0);
  EXPECT_EQ(run.server().store().Participants().size(), 1u);
}

TEST(ExperimentServerHardening, TimesMustExist) {
  // By hand: 2024 and 2000 are leap years, 2023 and 1900 are not; April has 30 days.
  for (const char* good :
       {"2026-12-13T16:40:00.123Z", "2024-02-29T00:00:00Z", "2000-02-29T12:00:00.5Z",
        "2026-12-31T23:59:59.999999999Z", "2026-01-31T00:00:00Z", "2026-04-30T10:00:00Z"})
    EXPECT_TRUE(IsIsoTime(good)) << good;
  for (const char* bad :
       {"2026-13-45T99:99:99Z", "2023-02-29T00:00:00Z", "1900-02-29T00:00:00Z",
        "2026-04-31T00:00:00Z", "2026-00-10T00:00:00Z", "2026-01-00T00:00:00Z",
        "2026-12-13T24:00:00Z", "2026-12-13T23:60:00Z", "2026-12-31T23:59:60Z",
        "2026-12-13T16:40:00", "2026-12-13T16:40:00+01:00", "2026-12-13 16:40:00Z",
        "2026-12-13T16:40:00.Z", "2026-12-13T16:40:00.1234567890Z"})
    EXPECT_FALSE(IsIsoTime(bad)) << bad;

  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string token = Body(c.Post("/api/participants", "{}", "application/json"))["token"];
  for (const char* field : {"presented_at", "answered_at"}) {
    Json a = Answer("nil", 0, "b");
    a[field] = "2026-13-45T99:99:99Z";  // an impossible date, stored before
    auto r = Submit(c, token, a);
    EXPECT_EQ(r->status, 400) << r->body;
    EXPECT_NE(Body(r)["error"].get<std::string>().find(field), std::string::npos) << r->body;
  }
  auto e = c.Post("/api/events", Bearer(token),
                  R"({"kind": "stall", "at": "2026-02-30T00:00:00Z"})", "application/json");
  EXPECT_EQ(e->status, 400);
  EXPECT_NE(Body(e)["error"].get<std::string>().find("'at'"), std::string::npos) << e->body;
  EXPECT_EQ(run.server().store().ResponseCount(), 0);
  EXPECT_EQ(run.server().store().EventCount(), 0);
  EXPECT_EQ(Submit(c, token, Answer("nil", 0, "b"))->status, 200);
}

TEST(ExperimentServerHardening, RetriedCreationWithTheSameKeyIsTheSameParticipant) {
  TempDir dir;
  Running run(dir);
  httplib::Client c = run.Client();
  const std::string key = "0123456789abcdef0123456789abcdef";
  const std::string body = Json{{"language", "fr"}, {"idempotency_key", key}}.dump();
  auto first = c.Post("/api/participants", body, "application/json");
  ASSERT_EQ(first->status, 201) << first->body;
  auto retry = c.Post("/api/participants", body, "application/json");  // the answer was lost
  ASSERT_EQ(retry->status, 200) << retry->body;
  EXPECT_EQ(Body(retry), Body(first));  // same participant, same token
  EXPECT_EQ(Body(first)["participant"], "p0001");
  EXPECT_EQ(run.server().store().Participants().size(), 1u);
  // Another key (another page) is another participant; no key, as before, too.
  auto other = c.Post("/api/participants",
                      Json{{"idempotency_key", "fedcba9876543210fedcba9876543210"}}.dump(),
                      "application/json");
  EXPECT_EQ(Body(other)["participant"], "p0002");
  EXPECT_EQ(Body(c.Post("/api/participants", "{}", "application/json"))["participant"], "p0003");
  // The same key for another language is a conflict, and a key that is not one a 400.
  auto conflict =
      c.Post("/api/participants", Json{{"language", "en"}, {"idempotency_key", key}}.dump(),
             "application/json");
  EXPECT_EQ(conflict->status, 409) << conflict->body;
  for (const char* bad : {"short", "0123456789abcdef 0123456789abcdef", "é0123456789abcdef"}) {
    auto r = c.Post("/api/participants", Json{{"idempotency_key", bad}}.dump(), "application/json");
    EXPECT_EQ(r->status, 400) << bad;
  }
  EXPECT_EQ(run.server().store().Participants().size(), 3u);
  // Simultaneous retries of one creation make one participant.
  std::vector<std::thread> clicks;
  std::atomic<int> ok = 0;
  const std::string racing = Json{{"idempotency_key", "race-race-race-race-race-race-01"}}.dump();
  for (int k = 0; k < 6; ++k)
    clicks.emplace_back([&] {
      httplib::Client own = run.Client();
      auto r = own.Post("/api/participants", racing, "application/json");
      if (r && (r->status == 200 || r->status == 201) && Body(r)["participant"] == "p0004") ++ok;
    });
  for (auto& t : clicks) t.join();
  EXPECT_EQ(ok, 6);
  EXPECT_EQ(run.server().store().Participants().size(), 4u);
}

TEST(ExperimentServerHardening, SecondServerOnTheSameFolderIsRefused) {
  TempDir dir;
  Running run(dir);
  try {
    ExperimentServer second(dir.path(), ServerOptions{});
    ADD_FAILURE() << "a second server opened the same store";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("in use by another plavis serve (process " +
                                         std::to_string(::getpid())),
              std::string::npos)
        << e.what();
  }
  const auto r = testing::RunPlavis("serve '" + dir.path().string() + "' --port 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("store.sqlite is in use by another plavis serve"), std::string::npos)
      << r.err;
  EXPECT_EQ(run.Client().Get("/api/config")->status, 200);  // the first server is unharmed
}

TEST(ExperimentServerHardening, DamagedStoreAtStartUpIsAnErrorAndLeftAsItIs) {
  TempDir dir;
  WriteSmallExperiment(dir.path());
  {
    Running run(dir.path());
    httplib::Client c = run.Client();
    for (int k = 0; k < 40; ++k)
      ASSERT_EQ(c.Post("/api/participants", "{}", "application/json")->status, 201);
  }  // closed: SQLite checkpoints the WAL into store.sqlite and removes it
  const std::filesystem::path db = dir / "store.sqlite";
  ASSERT_FALSE(std::filesystem::exists(dir / "store.sqlite-wal"));
  const std::string whole = core::ReadFile(db);
  ASSERT_GE(whole.size(), 4u * 4096u);  // 40 plans of 8 trials: several pages
  const std::string half = whole.substr(0, (whole.size() / 2 / 4096) * 4096);
  for (const auto& [bytes, message] :
       {std::pair<std::string, std::string>{half, "the store is damaged"},
        {"", "the store is an empty file"},
        {std::string(4096, 'z'), "not a usable plavis experiment store"}}) {
    WriteText(db, bytes);
    const auto r = testing::RunPlavis("serve '" + dir.path().string() + "' --port 0");
    EXPECT_EQ(r.exit_code, 2) << message;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(core::ReadFile(db), bytes) << message << ": the file was modified";
  }
}

// ---- idle keep-alive connections hold no worker ------------------------------------

/// A keep-alive request for the design (no body, no token).
constexpr const char* kConfigRequest = "GET /api/config HTTP/1.1\r\nHost: x\r\n\r\n";

/// `n` keep-alive connections, each of which has made one request and been answered 200.
std::vector<std::unique_ptr<RawConnection>> IdleConnections(int port, int n) {
  std::vector<std::unique_ptr<RawConnection>> idle;
  for (int k = 0; k < n; ++k) {
    idle.push_back(std::make_unique<RawConnection>(port));
    EXPECT_TRUE(idle.back()->connected());
    idle.back()->Send(kConfigRequest);
  }
  for (auto& c : idle) EXPECT_EQ(StatusOf(c->ReadResponse()), 200);
  return idle;
}

TEST(ExperimentServerKeepAlive, IdleConnectionsFarBeyondTheWorkersLetANewClientThrough) {
  TempDir dir;
  Running run(dir, {.threads = 2, .keep_alive_s = 30});
  // 300 browsers that loaded the page and keep their connection open, 150 times the workers:
  // with a worker per connection they would hold both for their whole keep-alive (30 s).
  auto idle = IdleConnections(run.port(), 300);
  const auto t0 = Clock::now();
  httplib::Client c = run.Client();
  c.set_keep_alive(true);
  c.set_read_timeout(20);
  auto created = c.Post("/api/participants", "{}", "application/json");
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const std::string token = Body(created)["token"];
  auto next = c.Get("/api/next", Bearer(token));
  ASSERT_TRUE(next);
  EXPECT_EQ(Body(next)["trial"], 0);
  auto answer = Submit(c, token, Answer("nil", 0, "b"));
  ASSERT_TRUE(answer);
  EXPECT_EQ(Body(answer), (Json{{"stored", true}, {"duplicate", false}}));
  const double waited = SecondsSince(t0);
  // Three calls of about a millisecond each; 1 s of margin on a loaded 2-core machine.
  EXPECT_LT(waited, 1.0) << "idle keep-alive connections held the workers";
  EXPECT_EQ(run.server().store().ResponseCount(), 1);
  // Every idle connection is still open, and its next request is answered on it.
  for (auto& k : idle) {
    ASSERT_TRUE(k->Send(kConfigRequest));
    const std::string r = k->ReadResponse();
    EXPECT_EQ(StatusOf(r), 200);
    EXPECT_EQ(BodyOf(r)["name"], ExperimentOneJson()["name"]);
    EXPECT_FALSE(k->closed());
  }
  std::fprintf(stderr, "keep-alive: 3 calls past 300 idle connections on 2 workers: %.3f s\n",
               waited);
}

TEST(ExperimentServerKeepAlive, AConnectionIdleWithinTheKeepAliveIsServedAndPastItClosed) {
  TempDir dir;
  Running run(dir, {.threads = 1, .keep_alive_s = 2});
  auto idle = IdleConnections(run.port(), 3);
  // 1.2 s of silence (under the 2 s keep-alive), then the next request on the same connection.
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  ASSERT_TRUE(idle[0]->Send(kConfigRequest));
  EXPECT_EQ(StatusOf(idle[0]->ReadResponse()), 200);
  // The two others have now been idle for 1.2 s, and idle[0] for none: 1.3 s more puts the
  // two past their keep-alive (closed by the server, at most 0.1 s late), idle[0] within it.
  std::this_thread::sleep_for(std::chrono::milliseconds(1300));
  for (int k : {1, 2}) {
    EXPECT_EQ(idle[k]->ReadUntilClosed(0.5), "");
    EXPECT_TRUE(idle[k]->closed()) << "connection " << k << " outlived its keep-alive";
  }
  ASSERT_TRUE(idle[0]->Send(kConfigRequest));
  EXPECT_EQ(StatusOf(idle[0]->ReadResponse()), 200);
  EXPECT_FALSE(idle[0]->closed());
}

TEST(ExperimentServerKeepAlive, SilentNewConnectionsAreClosedAtTheRequestTimeout) {
  TempDir dir;
  Running run(dir, {.request_timeout_ms = 500, .threads = 2});
  // 50 connections that never send a byte: parked from their acceptance, closed when their
  // first request's time (500 ms from the acceptance) is up, without holding the workers.
  std::vector<std::unique_ptr<RawConnection>> silent;
  for (int k = 0; k < 50; ++k) silent.push_back(std::make_unique<RawConnection>(run.port()));
  const auto t0 = Clock::now();
  auto r = run.Client().Get("/api/config");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_LT(SecondsSince(t0), 0.4) << "silent connections held the workers";
  for (auto& k : silent) {
    EXPECT_EQ(k->ReadUntilClosed(2.0), "");
    EXPECT_TRUE(k->closed());
  }
  // Closed at 0.5 s (+ the park's 0.1 s tick), not at the 5 s keep-alive.
  EXPECT_LT(SecondsSince(t0), 1.5);
}

TEST(ExperimentServerKeepAlive, PastTheIdleCapTheConnectionsNearestTheirDeadlineAreClosed) {
  TempDir dir;
  Running run(dir, {.threads = 2, .max_idle_connections = 4});
  EXPECT_EQ(run.server().max_idle_connections(), 4u);
  // Ten connections parked one after the other: each new one past the fourth closes the one
  // parked first (the nearest its keep-alive deadline), so 0-5 are closed and 6-9 kept.
  std::vector<std::unique_ptr<RawConnection>> idle;
  for (int k = 0; k < 10; ++k) {
    idle.push_back(std::make_unique<RawConnection>(run.port()));
    idle.back()->Send(kConfigRequest);
    EXPECT_EQ(StatusOf(idle.back()->ReadResponse()), 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // parked before the next
  }
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(idle[k]->ReadUntilClosed(0.5), "");
    EXPECT_TRUE(idle[k]->closed()) << "connection " << k;
  }
  for (int k = 6; k < 10; ++k) {
    ASSERT_TRUE(idle[k]->Send(kConfigRequest));
    EXPECT_EQ(StatusOf(idle[k]->ReadResponse()), 200) << "connection " << k;
    EXPECT_FALSE(idle[k]->closed()) << "connection " << k;
  }
}

TEST(ExperimentServerKeepAlive, TheOpenFileLimitIsRaisedToItsHardLimit) {
  rlimit limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &limit), 0);
  TempDir dir;
  Running run(dir, {.threads = 8});
  ASSERT_EQ(run.Client().Get("/api/config")->status, 200);  // serving (a Stop() before is lost)
  const long hard = limit.rlim_max == RLIM_INFINITY ? 1L << 20 : static_cast<long>(limit.rlim_max);
  EXPECT_EQ(run.server().open_file_limit(), hard);
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &limit), 0);
  EXPECT_EQ(static_cast<long>(limit.rlim_cur), hard);
  // The idle cap left the workers (a stimulus file each) and 64 descriptors aside.
  EXPECT_EQ(run.server().max_idle_connections(), static_cast<std::size_t>(hard - 2 * 8 - 64));
}

// ServeBytes is the server's request handling without a socket (the fuzz harness's way in):
// two pipelined requests get their two answers, in order, and a body over the limit its 413,
// which closes the connection (the third request is not read).
TEST(ExperimentServer, ServesOneConnectionsBytesWithoutASocket) {
  TempDir dir;
  WriteSmallExperiment(dir.path());
  ExperimentServer server(dir.path(), ServerOptions{});
  const std::string big(17 * 1024, 'x');
  const std::string out = server.ServeBytes(
      "GET /api/design HTTP/1.1\r\nHost: x\r\n\r\n"
      "GET /stimuli/nil/nil_aba.mp4 HTTP/1.1\r\nHost: x\r\nRange: bytes=2-5\r\n\r\n"
      "POST /api/participants HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
      "Content-Length: " +
      std::to_string(big.size()) + "\r\n\r\n" + big +
      "GET /api/design HTTP/1.1\r\nHost: x\r\n\r\n");
  ASSERT_EQ(out.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << out.substr(0, 200);
  EXPECT_NE(out.find("\"responses\""), std::string::npos);
  // FakeBytes: byte k is 'A' + k mod 26, so bytes 2-5 are "CDEF".
  const std::size_t partial = out.find("HTTP/1.1 206 Partial Content\r\n");
  ASSERT_NE(partial, std::string::npos);
  EXPECT_NE(out.find("\r\n\r\nCDEF", partial), std::string::npos) << out.substr(partial, 400);
  const std::size_t too_large = out.find("HTTP/1.1 413 ", partial);
  ASSERT_NE(too_large, std::string::npos);
  EXPECT_EQ(out.find("HTTP/1.1 ", too_large + 1), std::string::npos) << "read past the 413";
}

TEST(ExperimentServer, TokensAre128RandomBits) {
  const std::string a = RandomToken(), b = RandomToken();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);  // equal with probability 2^-128
}

TEST(ExperimentServer, BadExperimentFolderIsAnInputError) {
  TempDir dir;
  WriteSmallExperiment(dir.path());
  Json d = Json::parse(core::ReadFile(dir / "experiment.json"));
  d["sessions"][1]["condition"] = "plf";
  WriteText(dir / "experiment.json", d.dump());
  EXPECT_THROW(ExperimentServer(dir.path(), ServerOptions{}), core::InputError);
  ServerOptions bad;
  bad.port = 70000;
  EXPECT_THROW(bad.Check(), core::InputError);
}

}  // namespace
}  // namespace plavis::experiment
