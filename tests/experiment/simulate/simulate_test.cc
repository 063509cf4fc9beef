// Virtual participants: the perceptual model's formulas against values computed by hand, and
// whole runs through an in-process server (experiment/server) on a fixture set of fake media
// files: completion, the export, the "sim-" ids, the order of the conditions, reproducibility,
// retries after lost acknowledgements, and `plavis analyze log` on the export.
#include "experiment/simulate/simulate.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json.h"
#include "core/text.h"
#include "experiment/server/server.h"
#include "tests/experiment/running_server.h"
#include "tests/test_util.h"
// clang-format off
#include <httplib.h>  // after Eigen (test_util.h): <resolv.h>'s macro _res
// clang-format on

namespace plavis::experiment {
namespace {

// The model's formulas written out by hand: a few exp, products and divisions of values of order 1.
constexpr double kHandFormula = 1e-12;
// A value written with 6 decimals.
constexpr double kSixDecimals = 1e-6;
// Values of an independent Python transcription of the formulas, written with 4 decimals.
constexpr double kFourDecimals = 1e-4;
// A median reaction time in ms (hundreds) through exp and log.
constexpr double kMedianRtMs = 1e-9;
// 20000 draws: 4 standard errors of the mean of ln RT (0.0025), 5.7 of its standard deviation
// (0.00175).
constexpr double kSampledLogRt = 0.01;

namespace fs = std::filesystem;
using core::Json;
using testing::RunPlavis;
using testing::TempDir;
using testing::WriteText;

const std::vector<std::string> kConsonants = {"b", "d", "g", "v", "z", "Z", "R", "l", "m", "n"};

// ---- the model ------------------------------------------------------------------------------

PerceptualModel Model() { return PerceptualModel(kConsonants, PerceptualModelOptions{}); }

double At(const std::vector<double>& p, const std::string& label) {
  for (std::size_t i = 0; i < kConsonants.size(); ++i)
    if (kConsonants[i] == label) return p[i];
  return -1;
}

TEST(PerceptualModel, AuditorySupportByHand) {
  const PerceptualModel m = Model();
  const VirtualTraits zero;
  // At s = s50 = -6 dB: P_A = 0.1 + 0.87 / 2 = 0.535. Off-diagonal similarities from b (stop,
  // labial): d 0.5 (stop, 1 place step), g 0.125 (3 steps), v 0.3, m 0.3 (other manner, same
  // place), z l n 0.15, Z 0.075, R 0.0375: sum 1.7875; a_d = 0.465 · 0.5 / 1.7875 = 0.130070.
  const std::vector<double> a = m.AuditorySupport("b", -6, zero);
  EXPECT_NEAR(At(a, "b"), 0.535, kHandFormula);
  EXPECT_NEAR(At(a, "d"), 0.465 * 0.5 / 1.7875, kHandFormula);
  EXPECT_NEAR(At(a, "R"), 0.465 * 0.0375 / 1.7875, kHandFormula);
  double sum = 0;
  for (double x : a) sum += x;
  EXPECT_NEAR(sum, 1, kHandFormula);
  // Confusions grow as the SNR falls: at -24 dB, P_A = 0.1 + 0.87 / (1 + e^3) = 0.141229.
  EXPECT_NEAR(m.AuditoryCorrect(-24, zero), 0.1 + 0.87 / (1 + std::exp(3.0)), kHandFormula);
  // A participant offset u = 1 moves the curve right by w · u = 6 dB: P_A(0 dB) = P_A(-6) with
  // u = 0.
  VirtualTraits slow;
  slow.auditory_offset = 1;
  EXPECT_NEAR(m.AuditoryCorrect(0, slow), 0.535, kHandFormula);
}

TEST(PerceptualModel, FlmpByHand) {
  const PerceptualModel m = Model();
  const VirtualTraits zero;
  // nil carries no visual information: FLMP returns the auditory support.
  const std::vector<double> nil = m.Probabilities("b", "b", "nil", -6, zero);
  EXPECT_NEAR(At(nil, "b"), 0.535, kHandFormula);
  // natural, [aba] at -6 dB: V = e^(24/6) = e^4 for b, its viseme partner m gets V^0.5 = e^2,
  // the rest 1. a_m = 0.465 · 0.3 / 1.7875; the others sum to 0.465 - a_m.
  // P(b) = 0.535 e^4 / (0.535 e^4 + a_m e^2 + 0.465 - a_m) = 0.968064.
  const double a_m = 0.465 * 0.3 / 1.7875;
  const double e4 = std::exp(4.0), e2 = std::exp(2.0);
  const std::vector<double> natural = m.Probabilities("b", "b", "natural", -6, zero);
  EXPECT_NEAR(At(natural, "b"), 0.535 * e4 / (0.535 * e4 + a_m * e2 + 0.465 - a_m), kHandFormula);
  EXPECT_NEAR(At(natural, "b"), 0.968064, kSixDecimals);
  // McGurk, audio b + video g at +6 dB (values from an independent Python transcription of the
  // formulas): nil b 0.8663; natural b 0.4391, d 0.1401, g 0.2587 (the video pulls b towards g
  // and its non-labial partner d); plf in between, b 0.6723.
  EXPECT_NEAR(At(m.Probabilities("b", "g", "nil", 6, zero), "b"), 0.8663, kFourDecimals);
  const std::vector<double> mcgurk = m.Probabilities("b", "g", "natural", 6, zero);
  EXPECT_NEAR(At(mcgurk, "b"), 0.4391, kFourDecimals);
  EXPECT_NEAR(At(mcgurk, "d"), 0.1401, kFourDecimals);
  EXPECT_NEAR(At(mcgurk, "g"), 0.2587, kFourDecimals);
  EXPECT_NEAR(At(m.Probabilities("b", "g", "plf", 6, zero), "b"), 0.6723, kFourDecimals);
}

TEST(PerceptualModel, ResponseTimesAreLogNormalAroundTheMedian) {
  const PerceptualModel m = Model();
  const VirtualTraits zero;
  // A certain answer: H = 0, median 700 ms; a uniform one: H = log2 10, median 1200 ms.
  std::vector<double> certain(10, 0.0);
  certain[0] = 1;
  EXPECT_NEAR(m.MedianRtMs(certain, zero), 700, kMedianRtMs);
  EXPECT_NEAR(m.MedianRtMs(std::vector<double>(10, 0.1), zero), 1200, kMedianRtMs);
  // The log of the drawn times: mean ln 700, sd 0.35 (20000 draws: se of the mean 0.0025).
  core::Rng rng(7);
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = std::log(m.DrawRtMs(certain, zero, rng));
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, std::log(700.0), kSampledLogRt);
  EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 0.35, kSampledLogRt);
}

TEST(PerceptualModel, BadButtonsAndOptionsAreInputErrors) {
  EXPECT_THROW(PerceptualModel({"b", "x"}, PerceptualModelOptions{}), core::InputError);
  PerceptualModelOptions bad;
  bad.width_db = 0;
  EXPECT_THROW(PerceptualModel(kConsonants, bad), core::InputError);
  EXPECT_THROW(Model().Probabilities("b", "q", "nil", 0, {}), core::InputError);
  SimulationOptions o;
  o.server_url = "localhost:8080";
  EXPECT_THROW(o.Check(), core::InputError);
  o.server_url = "http://127.0.0.1:1";
  o.participants = 0;
  EXPECT_THROW(o.Check(), core::InputError);
}

// ---- runs through the server ----------------------------------------------------------------

constexpr int kPractice = 2;
constexpr int kScored = 10 * 3 * 2;  // 10 consonants × vowels a i u × SNRs -24, -18 dB
constexpr int kTrials = 3 * (kPractice + kScored);

/// An experiment folder: sessions nil, natural, plf (2 practice trials each) over fake media
/// files, every consonant with its own video, at -24 and -18 dB.
void WriteExperiment(const fs::path& dir) {
  const fs::path set = dir / "stimuli";
  Json files = Json::array();
  for (const char* cond : {"nil", "natural", "plf"}) {
    fs::create_directories(set / cond);
    for (const char* vowel : {"a", "i", "u"})
      for (const std::string& c : kConsonants)
        for (int snr : {-24, -18}) {
          const std::string id =
              core::Format("%s_%s%s%s_snr%d", cond, vowel, c.c_str(), vowel, snr);
          const std::string file = std::string(cond) + "/" + id + ".mp4";
          WriteText(set / file, "fake");
          files.push_back({{"file", file},
                           {"id", id},
                           {"condition", cond},
                           {"container", "mp4"},
                           {"vowel", vowel},
                           {"audio_consonant", c},
                           {"video_consonant", c},
                           {"snr_db", snr}});
        }
  }
  WriteText(set / "manifest.json", Json{{"files", files}}.dump());
  Json d = ExperimentOneJson();
  d["sessions"] = Json::array();
  for (const char* cond : {"nil", "natural", "plf"})
    d["sessions"].push_back({{"name", cond}, {"condition", cond}, {"practice", kPractice}});
  WriteText(dir / "experiment.json", d.dump(2));
}

/// The shared fixture with 8 worker threads (several virtual participants at once).
class Running : public testing::RunningServer {
 public:
  explicit Running(const fs::path& dir) : RunningServer(dir, 8) {}
};

/// The export's rows as maps column → value.
std::vector<std::map<std::string, std::string>> Rows(const std::string& tsv) {
  std::vector<std::map<std::string, std::string>> rows;
  std::istringstream in(tsv);
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::size_t start = 0;
    for (std::size_t tab; (tab = line.find('\t', start)) != std::string::npos; start = tab + 1)
      f.push_back(line.substr(start, tab - start));
    f.push_back(line.substr(start));
    if (header.empty()) {
      header = f;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(row);
  }
  return rows;
}

SimulationOptions Options(const std::string& url, int participants, std::uint64_t seed) {
  SimulationOptions o;
  o.server_url = url;
  o.participants = participants;
  o.seed = seed;
  o.retry_initial_ms = 1;
  o.retry_max_ms = 8;
  return o;
}

TEST(Simulate, ThreeParticipantsCompleteInConditionOrder) {
  TempDir dir;
  WriteExperiment(dir.path());
  Running run(dir.path());
  SimulationOptions o = Options(run.Url(), 3, 20050704);
  o.concurrency = 3;
  const SimulationSummary s = RunSimulation(o);
  EXPECT_EQ(s.participants, 3);
  EXPECT_EQ(s.responses_submitted, 3 * kTrials);
  EXPECT_EQ(s.duplicates, 0);
  EXPECT_EQ(s.rejected, 0);
  EXPECT_EQ(s.retries, 0);
  EXPECT_EQ(s.submit_latency_ms.size(), static_cast<std::size_t>(3 * kTrials));

  const std::string tsv = run.server().store().ExportTsv();
  const auto rows = Rows(tsv);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(3 * kTrials));
  std::map<std::string, int> per_participant;
  std::map<std::string, std::pair<int, int>> correct;  // condition → (correct, scored)
  for (const auto& r : rows) {
    ++per_participant[r.at("participant")];
    if (r.at("practice") == "1") continue;
    correct[r.at("condition")].first += r.at("correct") == "1";
    ++correct[r.at("condition")].second;
  }
  ASSERT_EQ(per_participant.size(), 3u);
  for (const auto& [id, n] : per_participant) {
    EXPECT_EQ(id.rfind("sim-", 0), 0u) << id;
    EXPECT_EQ(n, kTrials) << id;
  }
  EXPECT_EQ(per_participant.count("sim-0001"), 1u);
  for (const Participant& p : run.server().store().Participants()) EXPECT_TRUE(p.simulated);

  // Identification rates at low SNR (-24, -18 dB), from the model's formulas (header of
  // perceptual_model.h), averaged over the 10 consonants × 2 SNRs and over the traits
  // distribution by an independent Python transcription (Monte Carlo, 3000 replications of
  // 3 participants × 60 trials): nil 0.178 (sd of the 180-trial rate 0.035), natural 0.771
  // (0.057), plf 0.581 (0.064); natural − plf 0.190 (0.046), plf − nil 0.403 (0.064). At traits
  // 0, for instance, nil at -18 dB is P_A = 0.1 + 0.87/(1 + e^2) = 0.2037. Tolerance: 4 sd.
  auto rate = [&](const char* c) {
    return static_cast<double>(correct[c].first) / correct[c].second;
  };
  ASSERT_EQ(correct["nil"].second, 3 * kScored);
  std::printf("identification rates at -24/-18 dB: nil %.3f, natural %.3f, plf %.3f\n", rate("nil"),
              rate("natural"), rate("plf"));
  EXPECT_NEAR(rate("nil"), 0.178, 4 * 0.035);
  EXPECT_NEAR(rate("natural"), 0.771, 4 * 0.057);
  EXPECT_NEAR(rate("plf"), 0.581, 4 * 0.064);
  EXPECT_GT(rate("natural"), rate("plf"));
  EXPECT_GT(rate("plf"), rate("nil"));

  // `plavis analyze log` reads the export.
  WriteText(dir / "log.tsv", tsv);
  const auto r = RunPlavis("analyze log '" + (dir / "log.tsv").string() + "' --out '" +
                           (dir / "analysis").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json summary = Json::parse(core::ReadFile(dir / "analysis" / "summary.json"));
  EXPECT_EQ(summary["input"]["rows"], 3 * kTrials);
  EXPECT_EQ(summary["input"]["practice_excluded"], 3 * 3 * kPractice);
  EXPECT_EQ(summary["input"]["participants"], 3);

  const std::string text = FormatSummary(o, s);
  EXPECT_NE(text.find("SIMULATED"), std::string::npos);
  EXPECT_NE(text.find(core::Format("%d new, 0 duplicates", 3 * kTrials)), std::string::npos);
}

/// The (participant, session, trial, stimulus, response, rt_ms) columns of a run's export.
std::vector<std::string> Answers(int participants, std::uint64_t seed, int concurrency) {
  TempDir dir;
  WriteExperiment(dir.path());
  Running run(dir.path());
  SimulationOptions o = Options(run.Url(), participants, seed);
  o.concurrency = concurrency;
  RunSimulation(o);
  std::vector<std::string> out;
  for (const auto& r : Rows(run.server().store().ExportTsv()))
    out.push_back(r.at("participant") + " " + r.at("session") + " " + r.at("trial") + " " +
                  r.at("stimulus") + " " + r.at("response") + " " + r.at("rt_ms"));
  return out;
}

TEST(Simulate, SameSeedSameAnswers) {
  // One at a time, then both at once: the answers follow the stored id, not the timing.
  const std::vector<std::string> a = Answers(2, 11, 1);
  const std::vector<std::string> b = Answers(2, 11, 2);
  ASSERT_EQ(a.size(), static_cast<std::size_t>(2 * kTrials));
  EXPECT_EQ(a, b);
  // Another seed: the plans are the server's (same), the answers differ. With responses drawn
  // from distributions whose largest probability is < 0.97, 372 identical answers and times by
  // chance have probability < 0.97^372 ≈ 1e-5.
  const std::vector<std::string> c = Answers(2, 12, 1);
  ASSERT_EQ(c.size(), a.size());
  EXPECT_NE(a, c);
}

/// A proxy in front of the server that forwards every call but, for every 10th POST
/// /api/responses, answers 503 after forwarding it: the response is stored, its acknowledgement
/// lost, as when a connection drops.
class LossyProxy {
 public:
  explicit LossyProxy(int upstream_port) : upstream_port_(upstream_port) {
    auto forward = [this](const httplib::Request& req, httplib::Response& res) {
      httplib::Client up("127.0.0.1", upstream_port_);
      httplib::Headers h;
      if (req.has_header("Authorization"))
        h.emplace("Authorization", req.get_header_value("Authorization"));
      const httplib::Result r = req.method == "POST"
                                    ? up.Post(req.path, h, req.body, "application/json")
                                    : up.Get(req.path, h);
      if (!r) {
        res.status = 502;
        return;
      }
      std::lock_guard lock(mutex_);
      if (req.path == "/api/responses") {
        bodies_.push_back(req.body);
        if (++submits_ % 10 == 0) {
          ++dropped_;
          res.status = 503;
          res.set_content(R"({"error": "acknowledgement lost"})", "application/json");
          return;
        }
      }
      res.status = r->status;
      res.set_content(r->body, r->get_header_value("Content-Type"));
    };
    server_.Get(".*", forward);
    server_.Post(".*", forward);
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
  }
  ~LossyProxy() {
    server_.stop();
    thread_.join();
  }
  std::string Url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  int dropped() const { return dropped_; }
  const std::vector<std::string>& bodies() const { return bodies_; }

 private:
  int upstream_port_;
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
  std::mutex mutex_;
  int submits_ = 0;
  int dropped_ = 0;
  std::vector<std::string> bodies_;
};

TEST(Simulate, LostAcknowledgementsAreRetriedWithTheSameBodyAndStoredOnce) {
  TempDir dir;
  WriteExperiment(dir.path());
  Running run(dir.path());
  const std::string url = run.Url();
  LossyProxy proxy(std::stoi(url.substr(url.rfind(':') + 1)));
  const SimulationSummary s = RunSimulation(Options(proxy.Url(), 1, 5));
  // kTrials = 186 submits succeed first or on retry; every 10th forwarded call (1 in 10 of
  // kTrials + retries) is dropped: 186 + d calls with d = floor((186 + d) / 10) → d = 20.
  EXPECT_EQ(proxy.dropped(), 20);
  EXPECT_EQ(s.retries, 20);
  EXPECT_EQ(s.retry_causes, (std::map<std::string, std::int64_t>{{"/api/responses HTTP 503", 20}}));
  EXPECT_EQ(s.duplicates, 20);
  EXPECT_EQ(s.responses_submitted, kTrials - 20);
  EXPECT_EQ(run.server().store().ResponseCount(), kTrials);
  // Each dropped call is followed by the identical body.
  const std::vector<std::string>& b = proxy.bodies();
  ASSERT_EQ(b.size(), static_cast<std::size_t>(kTrials + 20));
  for (std::size_t i = 9; i + 1 < b.size(); i += 10) EXPECT_EQ(b[i], b[i + 1]) << i;
}

TEST(Simulate, KeepAliveParticipantsBeyondTheWorkersFetchTheirMediaOnce) {
  // Ten participants keep their connection on a server of 8 workers (idle connections are
  // parked), and fetch what the page fetches.
  TempDir dir;
  WriteExperiment(dir.path());
  Running run(dir.path());
  SimulationOptions o = Options(run.Url(), 10, 20050704);
  o.concurrency = 10;
  o.keep_alive = true;
  o.fetch_media = true;
  const SimulationSummary s = RunSimulation(o);
  EXPECT_EQ(s.participants, 10);
  EXPECT_EQ(s.responses_submitted, 10 * kTrials);
  EXPECT_EQ(s.retries, 0);
  // Four page files each (/, style.css, app.js, /api/design).
  EXPECT_EQ(s.asset_latency_ms.size(), 10u * 4u);
  // Each distinct stimulus of a participant's stored plan once (no pre-video in this design),
  // every fixture file being the 4 bytes "fake".
  std::size_t distinct = 0;
  for (const Participant& p : run.server().store().Participants()) {
    std::set<std::string> files;
    for (const StoredTrial& t : run.server().store().Plan(p.id)) files.insert(t.stimulus.file);
    distinct += files.size();
  }
  EXPECT_EQ(s.stimulus_latency_ms.size(), distinct);
  EXPECT_EQ(s.stimulus_bytes, static_cast<std::int64_t>(4 * distinct));
  const std::string text = FormatSummary(o, s);
  EXPECT_NE(text.find(core::Format("SIMULATED stimulus fetch latency (%zu GETs)", distinct)),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("SIMULATED page asset fetch latency (40 GETs)"), std::string::npos) << text;
}

TEST(Simulate, CommandPrintsALabelledSummary) {
  TempDir dir;
  WriteExperiment(dir.path());
  Running run(dir.path());
  const auto r = RunPlavis("simulate --server " + run.Url() + " --participants 2 --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n)
    EXPECT_EQ(line.rfind("SIMULATED ", 0), 0u) << line;
  EXPECT_GE(n, 4);
  EXPECT_NE(r.out.find(core::Format("%d new, 0 duplicates", 2 * kTrials)), std::string::npos)
      << r.out;
  EXPECT_EQ(run.server().store().ResponseCount(), 2 * kTrials);
  // Bad options are usage errors (exit 2) naming the option.
  const auto bad = RunPlavis("simulate --server localhost:1 --participants 2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--server"), std::string::npos) << bad.err;
}

TEST(Simulate, AServerThatDropsTheSimulatedLabelIsRefused) {
  // A server whose participants are not "sim-": the simulator stops with a message.
  httplib::Server fake;
  fake.Get("/stimuli/manifest.json", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(R"({"files": []})", "application/json");
  });
  fake.Post("/api/participants", [](const httplib::Request&, httplib::Response& res) {
    res.status = 201;
    res.set_content(R"({"participant": "p0001", "token": "t", "responses": []})",
                    "application/json");
  });
  const int port = fake.bind_to_any_port("127.0.0.1");
  std::thread t([&] { fake.listen_after_bind(); });
  try {
    RunSimulation(Options("http://127.0.0.1:" + std::to_string(port), 1, 1));
    ADD_FAILURE() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not as sim-"), std::string::npos) << e.what();
  }
  fake.stop();
  t.join();
}

TEST(Simulate, ARetriedCreationSendsTheSameIdempotencyKey) {
  // A server whose first answer to the creation is lost (503): the simulator retries with the
  // same body, so the same key, which lets plavis serve return the participant it created.
  httplib::Server fake;
  std::mutex mutex;
  std::vector<Json> creations;
  fake.Get("/stimuli/manifest.json", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(R"({"files": []})", "application/json");
  });
  fake.Post("/api/participants", [&](const httplib::Request& req, httplib::Response& res) {
    std::lock_guard lock(mutex);
    creations.push_back(Json::parse(req.body));
    res.status = creations.size() == 1 ? 503 : 200;
    res.set_content(creations.size() == 1
                        ? R"({"error": "lost"})"
                        : R"({"participant": "sim-0001", "token": "t", "responses": []})",
                    "application/json");
  });
  const int port = fake.bind_to_any_port("127.0.0.1");
  std::thread t([&] { fake.listen_after_bind(); });
  try {
    RunSimulation(Options("http://127.0.0.1:" + std::to_string(port), 1, 1));
  } catch (const std::exception&) {
    // The fake has no /api/next: the run stops after the creation, which is what is checked.
  }
  fake.stop();
  t.join();
  ASSERT_EQ(creations.size(), 2u);
  const std::string key = creations[0].value("idempotency_key", "");
  EXPECT_EQ(key.size(), 32u);
  EXPECT_EQ(key.find_first_not_of("0123456789abcdef"), std::string::npos) << key;
  EXPECT_EQ(creations[1].value("idempotency_key", ""), key);
}

}  // namespace
}  // namespace plavis::experiment
