#include "experiment/server/server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <thread>

// test_util.h brings Eigen, which must come before httplib.h: httplib includes <resolv.h>,
// whose macro _res would rename a parameter of Eigen's templates.
#include "core/atomic_output.h"
#include "core/error.h"
#include "tests/experiment/running_server.h"
#include "tests/test_util.h"
// clang-format off
#include <httplib.h>
// clang-format on

namespace plavis::experiment {
namespace {

using core::Json;
using testing::TempDir;
using testing::WriteText;

/// The bytes of a fake stimulus: byte k = 'A' + k mod 26, so any range is known by hand.
std::string FakeBytes(int n) {
  std::string s(n, ' ');
  for (int k = 0; k < n; ++k) s[k] = static_cast<char>('A' + k % 26);
  return s;
}

/// An experiment folder: 3 nil and 3 natural stimuli ([aba], [ada], [aga] at 0 dB), sessions
/// nil (2 practice) and natural, fixed order, French overrides of two strings.
void WriteExperiment(const std::filesystem::path& dir) {
  const std::filesystem::path set = dir / "stimuli";
  Json files = Json::array();
  for (const char* cond : {"nil", "natural"}) {
    std::filesystem::create_directories(set / cond);
    for (const char* c : {"b", "d", "g"}) {
      const std::string file = std::string(cond) + "/" + cond + "_a" + c + "a.mp4";
      WriteText(set / file, FakeBytes(1000));
      files.push_back({{"file", file},
                       {"id", std::string(cond) + "_a" + c + "a"},
                       {"condition", cond},
                       {"container", "mp4"},
                       {"vowel", "a"},
                       {"audio_consonant", c},
                       {"video_consonant", c},
                       {"snr_db", 0}});
    }
  }
  WriteText(set / "manifest.json", Json{{"files", files}}.dump());
  WriteText(set / "crossfade.mp4", FakeBytes(100));
  WriteText(dir / "secret.txt", "outside the set");
  std::filesystem::create_symlink(dir / "secret.txt", set / "nil" / "link.mp4");
  Json d = ExperimentOneJson();
  d["sessions"] = Json::array({{{"name", "nil"},
                                {"condition", "nil"},
                                {"practice", 2},
                                {"instructions", "instructions_nil"}},
                               {{"name", "natural"},
                                {"condition", "natural"},
                                {"pre_video", "crossfade.mp4"},
                                {"warning", "warning_plf"}}});
  d["break_every"] = 4;
  d["strings"] = {{"fr", {{"instructions_nil", "Écoutez"}, {"warning_plf", "Attention"}}}};
  WriteText(dir / "experiment.json", d.dump(2));
}

/// The shared fixture, with the httplib client these tests use.
class Running : public testing::RunningServer {
 public:
  using RunningServer::RunningServer;
  httplib::Client Client() const { return httplib::Client("127.0.0.1", port()); }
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
  WriteExperiment(dir.path());
  Running run(dir.path());
  httplib::Client c = run.Client();

  auto created = c.Post("/api/participants", R"({"language": "fr"})", "application/json");
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const Json p = Body(created);
  EXPECT_EQ(p["participant"], "p0001");
  EXPECT_EQ(p["language"], "fr");
  const std::string token = p["token"];
  EXPECT_EQ(token.size(), 32u);
  EXPECT_EQ(p["responses"].size(), 10u);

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
  WriteExperiment(dir.path());
  Running run(dir.path());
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
  WriteExperiment(dir.path());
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
  WriteExperiment(dir.path());
  Running run(dir.path());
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
  WriteExperiment(dir.path());
  Running run(dir.path());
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
  WriteExperiment(dir.path());
  Running run(dir.path());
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
  WriteExperiment(dir.path());
  Running run(dir.path());
  httplib::Client c = run.Client();
  auto whole = c.Get("/stimuli/nil/nil_aba.mp4");
  ASSERT_EQ(whole->status, 200);
  EXPECT_EQ(whole->get_header_value("Content-Type"), "video/mp4");
  EXPECT_EQ(whole->body, FakeBytes(1000));
  auto part = c.Get("/stimuli/nil/nil_aba.mp4", {{"Range", "bytes=26-35"}});
  ASSERT_EQ(part->status, 206);
  EXPECT_EQ(part->body, "ABCDEFGHIJ");  // bytes 26 … 35: 'A' + (26 … 35) mod 26
  EXPECT_EQ(part->get_header_value("Content-Range"), "bytes 26-35/1000");
  auto tail = c.Get("/stimuli/nil/nil_aba.mp4", {{"Range", "bytes=990-"}});
  ASSERT_EQ(tail->status, 206);
  EXPECT_EQ(tail->body, FakeBytes(1000).substr(990));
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
  WriteExperiment(dir.path());
  Running run(dir.path());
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
  WriteExperiment(dir.path());
  Running run(dir.path());
  const int port = run.port();
  const auto r =
      testing::RunPlavis("serve '" + dir.path().string() + "' --port " + std::to_string(port));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot listen on 127.0.0.1:" + std::to_string(port)), std::string::npos)
      << r.err;
  EXPECT_EQ(run.Client().Get("/api/config")->status, 200);  // the first server is unharmed
}

TEST(ExperimentServer, SimultaneousDoubleSubmitsAreStoredOnce) {
  TempDir dir;
  WriteExperiment(dir.path());
  Running run(dir.path());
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
  WriteExperiment(dir.path());
  Running run(dir.path());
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

TEST(ExperimentServer, TokensAre128RandomBits) {
  const std::string a = RandomToken(), b = RandomToken();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);  // equal with probability 2^-128
}

TEST(ExperimentServer, BadExperimentFolderIsAnInputError) {
  TempDir dir;
  WriteExperiment(dir.path());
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
