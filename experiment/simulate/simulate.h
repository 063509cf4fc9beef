#pragma once
// Virtual participants (docs/EXPERIMENT-SIMULATE.md): N simulated
// people who take the experiment through the same HTTP API as the page (docs/EXPERIMENT.md "HTTP
// API"), created with {"simulated": true} so that the server stores them as "sim-NNNN", and who
// answer every trial from the perceptual model of perceptual_model.h. They write nothing but
// through the API. What the stimuli are (audio and video consonant, condition, SNR) they read from
// the set's manifest, GET /stimuli/manifest.json, as the page's files are served.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/random.h"
#include "experiment/simulate/perceptual_model.h"

namespace plavis::experiment {

struct SimulationOptions {
  std::string server_url;  ///< "http://127.0.0.1:8080" (http only)
  int participants = 17;   ///< thesis experiment I: 17 participants
  std::uint64_t seed = core::kDefaultSeed;
  int concurrency = 1;   ///< participants answering at the same time (threads)
  std::string language;  ///< asked at creation; empty = the design's default
  /// The presentation before the buttons are enabled (rt_first_frame_ms = this + rt_ms), and
  /// the pause between an answer and the next stimulus, on the participants' virtual clock.
  double presentation_ms = 1500;
  double inter_trial_ms = 300;
  /// 0: answer as fast as the server allows (load test); 1: wait rt_first_frame_ms in real
  /// time before each answer, as a person would; in between, scaled.
  double pace = 0;
  /// Network errors, timeouts, 5xx, 408 and 429 are retried with the identical body after
  /// retry_initial_ms, doubling up to retry_max_ms (the page's policy, contract "Page needs" 9),
  /// at most max_retries times per call.
  int max_retries = 10;
  double retry_initial_ms = 250;
  double retry_max_ms = 4000;
  double timeout_s = 10;
  /// One persistent HTTP/1.1 connection per participant, as a browser keeps, instead of one
  /// connection per call (the server parks idle connections: its workers need not match).
  bool keep_alive = false;
  /// Fetch what the page fetches, timed: before creating the participant the page and its
  /// assets (GET /, /static/style.css, /static/app.js, /api/design), and during each trial,
  /// before answering, every stimulus the server names (the current one, the session's
  /// pre-video and the preload list) that this participant has not fetched yet, whole. One
  /// request at a time on the participant's connection (a browser would run the preloads in
  /// parallel on up to 6).
  bool fetch_media = false;
  PerceptualModelOptions model;
  /// Throws InputError naming the option when a value is out of range.
  void Check() const;
};

struct SimulationSummary {
  int participants = 0;                      ///< created (and run to the end)
  std::vector<std::string> participant_ids;  ///< in the order the simulator started them
  std::int64_t responses_submitted = 0;      ///< answers acknowledged as newly stored
  std::int64_t duplicates = 0;               ///< acknowledged as duplicates (a retry after a loss)
  std::int64_t rejected = 0;                 ///< 409 / 400 answers (then /api/next is asked again)
  std::int64_t retries = 0;                  ///< re-sent requests, every call
  /// The retries by path and cause ("/api/responses HTTP 503", "/api/next Read": cpp-httplib's
  /// error name).
  std::map<std::string, std::int64_t> retry_causes;
  std::vector<double> submit_latency_ms;  ///< one per answered POST /api/responses attempt
  /// With fetch_media: one per page asset and per stimulus fetched (the successful attempt,
  /// body read whole), and the stimulus bytes received.
  std::vector<double> asset_latency_ms, stimulus_latency_ms;
  std::int64_t stimulus_bytes = 0;
  double wall_s = 0;
  /// Nearest-rank percentile of submit_latency_ms (0 when there is none).
  double LatencyPercentileMs(double percent) const;
};

/// Nearest-rank percentile of `values` (0 when empty): the smallest value with at least
/// `percent` % of the values at or below it.
double NearestRankPercentile(std::vector<double> values, double percent);

/// Runs the virtual participants to the end of their plans. The participant the server stores
/// as `id` draws their traits from Rng(mix(seed, id)) and each trial's answer from
/// Rng(mix(seed, id, session, trial)); the server's plan depends on the same index, so the same
/// seed on a fresh experiment gives the same log whatever the concurrency and the timing. Throws
/// InputError for bad options or a server that answers out of contract (naming the URL and the
/// status), core::Error when a call still fails after max_retries.
SimulationSummary RunSimulation(const SimulationOptions& options);

/// The summary as printed by `plavis simulate`, every line labelled SIMULATED.
std::string FormatSummary(const SimulationOptions& options, const SimulationSummary& summary);

}  // namespace plavis::experiment
