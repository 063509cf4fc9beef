#include "experiment/simulate/simulate.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "core/error.h"
#include "core/json.h"
#include "core/random.h"
#include "core/text.h"
// clang-format off
#include <httplib.h>  // after the project's headers (Eigen-free here; <resolv.h> defines _res)
// clang-format on

namespace plavis::experiment {
namespace {

using core::Json;
using Clock = std::chrono::steady_clock;

/// SplitMix64's finaliser (core::SplitMix64) folded over the words: the seeds of the
/// participants' and trials' generators.
std::uint64_t Mix(std::initializer_list<std::uint64_t> words) {
  std::uint64_t h = core::kGoldenGamma;
  for (std::uint64_t w : words) {
    h ^= w + core::kGoldenGamma + (h << 6) + (h >> 2);
    h = core::SplitMix64(h + core::kGoldenGamma);
  }
  return h;
}

/// What the simulation needs of a manifest row.
struct StimulusFacts {
  std::string condition, audio_consonant, video_consonant;
  double snr_db = 0;
};

/// Counters of one participant's run, added to the summary at its end.
struct Tally {
  std::int64_t stored = 0, duplicates = 0, rejected = 0, retries = 0;
  std::map<std::string, std::int64_t> causes;
  std::vector<double> latency_ms;
  std::vector<double> asset_ms, stimulus_ms;
  std::int64_t stimulus_bytes = 0;
};

/// One HTTP client with the retry policy of the page (contract "Page needs" 9).
class Caller {
 public:
  Caller(const SimulationOptions& options, Tally* tally)
      : options_(options), client_(options.server_url), tally_(tally) {
    const auto timeout = std::chrono::milliseconds(static_cast<long>(options.timeout_s * 1000));
    client_.set_connection_timeout(timeout);
    client_.set_read_timeout(timeout);
    client_.set_write_timeout(timeout);
    client_.set_keep_alive(options.keep_alive);
    // As browsers do: without it, on a persistent connection the body written after the
    // headers waits for the server's delayed ACK (Nagle's algorithm), 40 ms per call.
    client_.set_tcp_nodelay(true);
  }

  /// GET or POST (body non-null) with retries; returns the first answer that is not a network
  /// error, a timeout, a 5xx, 408 or 429. `latency` receives the duration of that attempt.
  httplib::Result Call(const std::string& path, const std::string* body, const std::string& token,
                       double* latency = nullptr) {
    httplib::Headers headers;
    if (!token.empty()) headers.emplace("Authorization", "Bearer " + token);
    double delay_ms = options_.retry_initial_ms;
    for (int attempt = 0;; ++attempt) {
      const auto start = Clock::now();
      httplib::Result r = body != nullptr ? client_.Post(path, headers, *body, "application/json")
                                          : client_.Get(path, headers);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      const bool transient = !r || r->status >= 500 || r->status == 408 || r->status == 429;
      if (!transient) {
        if (latency != nullptr) *latency = ms;
        return r;
      }
      if (attempt >= options_.max_retries)
        throw core::Error("simulate: " + options_.server_url + path + " still fails after " +
                          std::to_string(options_.max_retries) + " retries (" +
                          (r ? "HTTP " + std::to_string(r->status) + ": " + r->body
                             : httplib::to_string(r.error())) +
                          ")");
      ++tally_->retries;
      ++tally_->causes[path + " " +
                       (r ? "HTTP " + std::to_string(r->status) : httplib::to_string(r.error()))];
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay_ms));
      delay_ms = std::min(2 * delay_ms, options_.retry_max_ms);
    }
  }

 private:
  const SimulationOptions& options_;
  httplib::Client client_;
  Tally* tally_;
};

Json ParseAnswer(const httplib::Result& r, const std::string& what, int expected_status,
                 const std::string& url) {
  if (r->status != expected_status)
    throw core::InputError("simulate: " + url + what + ": expected HTTP " +
                           std::to_string(expected_status) + ", got " + std::to_string(r->status) +
                           ": " + r->body);
  try {
    return Json::parse(r->body);
  } catch (const Json::parse_error& e) {
    throw core::InputError("simulate: " + url + what + ": the answer is not JSON: " + e.what());
  }
}

std::map<std::string, StimulusFacts> ReadManifest(const SimulationOptions& options) {
  Tally ignored;
  Caller caller(options, &ignored);
  const std::string what = "/stimuli/manifest.json";
  const Json m = ParseAnswer(caller.Call(what, nullptr, ""), what, 200, options.server_url);
  if (!m.contains("files") || !m["files"].is_array())
    throw core::InputError("simulate: " + options.server_url + what +
                           ": 'files': expected the array of a stimulus-set manifest");
  std::map<std::string, StimulusFacts> out;
  for (const Json& f : m["files"]) {
    try {
      StimulusFacts s;
      s.condition = f.at("condition").get<std::string>();
      s.audio_consonant = f.at("audio_consonant").get<std::string>();
      s.video_consonant = f.at("video_consonant").get<std::string>();
      s.snr_db = f.at("snr_db").get<double>();
      out[f.at("file").get<std::string>()] = s;
    } catch (const Json::exception& e) {
      throw core::InputError(
          "simulate: " + options.server_url + what + ": a row of 'files' " +
          "lacks file/condition/audio_consonant/video_consonant/snr_db: " + e.what());
    }
  }
  return out;
}

/// A creation's idempotency key (docs/EXPERIMENT.md, POST /api/participants): 128 bits of
/// std::random_device (the kernel's random source on Linux) as 32 hex digits, drawn once per
/// virtual participant, so that a creation retried after a lost answer makes no second one.
std::string CreationKey() {
  std::random_device device;
  std::string key;
  for (int k = 0; k < 4; ++k) key += core::Format("%08x", static_cast<unsigned>(device()));
  return key;
}

/// GET `path` (retried as every call), expecting 200; returns the body's size and records the
/// successful attempt's duration in `latency_ms`.
std::size_t FetchTimed(Caller& caller, const std::string& url, const std::string& path,
                       const std::string& token, std::vector<double>& latency_ms) {
  double ms = 0;
  const httplib::Result r = caller.Call(path, nullptr, token, &ms);
  if (r->status != 200)
    throw core::InputError("simulate: " + url + path + ": expected HTTP 200, got " +
                           std::to_string(r->status) + ": " + r->body.substr(0, 200));
  latency_ms.push_back(ms);
  return r->body.size();
}

/// The page's own files, as a browser loads them before the participant starts.
void FetchAssets(Caller& caller, const std::string& url, Tally* tally) {
  for (const char* path : {"/", "/static/style.css", "/static/app.js", "/api/design"})
    FetchTimed(caller, url, path, "", tally->asset_ms);
}

/// The stimuli an /api/next answer names that were not fetched yet (the page keeps each in
/// memory from its first fetch: app.js preload()).
void FetchStimuli(Caller& caller, const std::string& url, const Json& next,
                  const std::string& token, std::set<std::string>& fetched, Tally* tally) {
  std::vector<std::string> wanted;
  if (next.contains("session_start") && next["session_start"].is_object() &&
      next["session_start"].value("pre_video", Json()).is_string())
    wanted.push_back(next["session_start"]["pre_video"].get<std::string>());
  wanted.push_back(next.at("stimulus_url").get<std::string>());
  for (const Json& u : next.value("preload", Json::array())) wanted.push_back(u.get<std::string>());
  for (const std::string& path : wanted)
    if (fetched.insert(path).second)
      tally->stimulus_bytes +=
          static_cast<std::int64_t>(FetchTimed(caller, url, path, token, tally->stimulus_ms));
}

/// A virtual participant from creation to the end of their plan; returns their id.
std::string RunParticipant(const SimulationOptions& options,
                           const std::map<std::string, StimulusFacts>& manifest, Tally* tally) {
  const std::string& url = options.server_url;
  Caller caller(options, tally);
  if (options.fetch_media) FetchAssets(caller, url, tally);
  Json create = {{"simulated", true}, {"idempotency_key", CreationKey()}};
  if (!options.language.empty()) create["language"] = options.language;
  const std::string create_body = create.dump();
  const httplib::Result created = caller.Call("/api/participants", &create_body, "");
  // 201, or 200 for a retry the server recognised by its key (the first answer was lost).
  const Json p = ParseAnswer(created, "/api/participants", created->status == 200 ? 200 : 201, url);
  const std::string id = p.value("participant", "");
  const std::string token = p.value("token", "");
  if (id.rfind("sim-", 0) != 0)
    throw core::InputError("simulate: " + url + " stored a virtual participant as \"" + id +
                           "\", not as sim-...: the server does not honour {\"simulated\": true}");
  std::vector<std::string> labels;
  for (const Json& b : p.at("responses")) labels.push_back(b.at("label").get<std::string>());
  const PerceptualModel model(labels, options.model);

  core::Rng trait_rng(Mix({options.seed, core::Fnv1a(id)}));
  const VirtualTraits traits = DrawTraits(options.model, trait_rng);
  auto clock = std::chrono::system_clock::now();  // the participant's virtual clock
  int consecutive_rejections = 0;
  std::set<std::string> fetched;
  for (;;) {
    const Json next = ParseAnswer(caller.Call("/api/next", nullptr, token), "/api/next", 200, url);
    if (next.value("done", false)) break;
    if (options.fetch_media) FetchStimuli(caller, url, next, token, fetched, tally);
    const std::string session = next.at("session").get<std::string>();
    const int trial = next.at("trial").get<int>();
    const std::string file = next.at("stimulus").get<std::string>();
    const auto facts = manifest.find(file);
    if (facts == manifest.end())
      throw core::InputError("simulate: " + url + "/api/next names stimulus \"" + file +
                             "\", which the set's manifest does not list");
    const StimulusFacts& s = facts->second;
    const std::vector<double> probabilities =
        model.Probabilities(s.audio_consonant, s.video_consonant, s.condition, s.snr_db, traits);
    core::Rng rng(Mix(
        {options.seed, core::Fnv1a(id), core::Fnv1a(session), static_cast<std::uint64_t>(trial)}));
    const int response = model.DrawResponse(probabilities, rng);
    const double rt_ms = model.DrawRtMs(probabilities, traits, rng);
    const double first_frame_ms = options.presentation_ms + rt_ms;
    const auto presented = clock;
    clock += std::chrono::microseconds(static_cast<std::int64_t>(first_frame_ms * 1000));
    const Json answer = {{"session", session},
                         {"trial", trial},
                         {"response", labels[response]},
                         {"rt_ms", std::round(rt_ms * 10) / 10},
                         {"rt_first_frame_ms", std::round(first_frame_ms * 10) / 10},
                         {"presented_at", core::Iso8601Utc(presented)},
                         {"answered_at", core::Iso8601Utc(clock)}};
    clock += std::chrono::microseconds(static_cast<std::int64_t>(options.inter_trial_ms * 1000));
    if (options.pace > 0)
      std::this_thread::sleep_for(
          std::chrono::duration<double, std::milli>(options.pace * first_frame_ms));
    const std::string body = answer.dump();
    double latency = 0;
    const httplib::Result r = caller.Call("/api/responses", &body, token, &latency);
    tally->latency_ms.push_back(latency);
    if (r->status == 200) {
      const Json a = Json::parse(r->body);
      ++(a.value("duplicate", false) ? tally->duplicates : tally->stored);
      consecutive_rejections = 0;
    } else if (r->status == 409 || r->status == 400) {
      // The server is the reference: ask /api/next where to go (as the page does).
      ++tally->rejected;
      if (++consecutive_rejections > 3)
        throw core::InputError("simulate: " + url + "/api/responses refused " + session + "/" +
                               std::to_string(trial) + " four times: " + r->body);
    } else {
      throw core::InputError("simulate: " + url + "/api/responses: HTTP " +
                             std::to_string(r->status) + ": " + r->body);
    }
  }
  return id;
}

}  // namespace

void SimulationOptions::Check() const {
  if (server_url.rfind("http://", 0) != 0 || server_url.size() <= 7)
    throw core::InputError("simulate --server: expected http://HOST:PORT, got \"" + server_url +
                           "\"");
  if (participants < 1) throw core::InputError("simulate --participants: expected >= 1");
  if (concurrency < 1) throw core::InputError("simulate --concurrency: expected >= 1");
  if (!(presentation_ms >= 0) || !(inter_trial_ms >= 0) || !(pace >= 0))
    throw core::InputError("simulate: presentation_ms, inter_trial_ms and pace: expected >= 0");
  if (max_retries < 0 || !(retry_initial_ms > 0) || retry_max_ms < retry_initial_ms ||
      !(timeout_s > 0))
    throw core::InputError(
        "simulate: expected max_retries >= 0, 0 < retry_initial_ms <= retry_max_ms, "
        "timeout_s > 0");
  model.Check();
}

double NearestRankPercentile(std::vector<double> v, double percent) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(percent / 100 * static_cast<double>(v.size()));
  const std::size_t i = static_cast<std::size_t>(std::clamp(rank, 1.0, double(v.size()))) - 1;
  return v[i];
}

double SimulationSummary::LatencyPercentileMs(double percent) const {
  return NearestRankPercentile(submit_latency_ms, percent);
}

SimulationSummary RunSimulation(const SimulationOptions& options) {
  options.Check();
  const auto start = Clock::now();
  const std::map<std::string, StimulusFacts> manifest = ReadManifest(options);

  SimulationSummary summary;
  summary.participant_ids.resize(options.participants);
  std::mutex mutex;
  std::atomic<int> next_k = 0;
  std::atomic<bool> failed = false;
  std::exception_ptr error;
  auto worker = [&] {
    for (int k = next_k++; k < options.participants && !failed; k = next_k++) {
      Tally tally;
      try {
        const std::string id = RunParticipant(options, manifest, &tally);
        std::lock_guard lock(mutex);
        summary.participant_ids[k] = id;
        ++summary.participants;
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
      std::lock_guard lock(mutex);
      summary.responses_submitted += tally.stored;
      summary.duplicates += tally.duplicates;
      summary.rejected += tally.rejected;
      summary.retries += tally.retries;
      for (const auto& [cause, n] : tally.causes) summary.retry_causes[cause] += n;
      summary.submit_latency_ms.insert(summary.submit_latency_ms.end(), tally.latency_ms.begin(),
                                       tally.latency_ms.end());
      summary.asset_latency_ms.insert(summary.asset_latency_ms.end(), tally.asset_ms.begin(),
                                      tally.asset_ms.end());
      summary.stimulus_latency_ms.insert(summary.stimulus_latency_ms.end(),
                                         tally.stimulus_ms.begin(), tally.stimulus_ms.end());
      summary.stimulus_bytes += tally.stimulus_bytes;
    }
  };
  std::vector<std::thread> threads;
  const int n_threads = std::min(options.concurrency, options.participants);
  for (int t = 0; t < n_threads; ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  summary.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

std::string FormatSummary(const SimulationOptions& options, const SimulationSummary& s) {
  std::string out;
  out += core::Format(
      "SIMULATED participants (virtual, ids sim-*; not data of real people): %d run on %s, "
      "seed %llu, concurrency %d\n",
      s.participants, options.server_url.c_str(), static_cast<unsigned long long>(options.seed),
      options.concurrency);
  out += core::Format(
      "SIMULATED responses submitted: %lld new, %lld duplicates, %lld rejected "
      "(409/400), %lld retries\n",
      static_cast<long long>(s.responses_submitted), static_cast<long long>(s.duplicates),
      static_cast<long long>(s.rejected), static_cast<long long>(s.retries));
  if (!s.retry_causes.empty()) {
    out += "SIMULATED retries by cause:";
    for (const auto& [cause, n] : s.retry_causes)
      out += core::Format(" %s %lld;", cause.c_str(), static_cast<long long>(n));
    out.back() = '\n';
  }
  out += core::Format(
      "SIMULATED submit latency (POST /api/responses, %zu calls): p50 %.2f ms, p95 %.2f ms, "
      "p99 %.2f ms, max %.2f ms\n",
      s.submit_latency_ms.size(), s.LatencyPercentileMs(50), s.LatencyPercentileMs(95),
      s.LatencyPercentileMs(99), s.LatencyPercentileMs(100));
  // Where the tail is: counts of submit calls by latency (a 1 s step is a SYN retransmission,
  // i.e. a connection refused by a full listen backlog).
  const double edges[] = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};
  std::vector<int> bins(std::size(edges) + 1, 0);
  for (double ms : s.submit_latency_ms)
    ++bins[std::upper_bound(std::begin(edges), std::end(edges), ms) - std::begin(edges)];
  out += "SIMULATED submit latency histogram (ms):";
  for (std::size_t i = 0; i < bins.size(); ++i)
    out += i < std::size(edges) ? core::Format(" <%g: %d;", edges[i], bins[i])
                                : core::Format(" >=%g: %d\n", edges[i - 1], bins[i]);
  auto fetches = [&out](const char* what, const std::vector<double>& ms) {
    if (ms.empty()) return;
    out += core::Format(
        "SIMULATED %s fetch latency (%zu GETs): p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", what,
        ms.size(), NearestRankPercentile(ms, 50), NearestRankPercentile(ms, 99),
        NearestRankPercentile(ms, 100));
  };
  fetches("page asset", s.asset_latency_ms);
  fetches("stimulus", s.stimulus_latency_ms);
  if (!s.stimulus_latency_ms.empty())
    out += core::Format("SIMULATED stimulus bytes received: %lld\n",
                        static_cast<long long>(s.stimulus_bytes));
  out += core::Format("SIMULATED run time: %.2f s (%.0f responses/s)\n", s.wall_s,
                      s.wall_s > 0 ? s.responses_submitted / s.wall_s : 0.0);
  return out;
}

}  // namespace plavis::experiment
