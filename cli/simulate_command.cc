// `plavis simulate`: virtual participants through a running `plavis serve`
// (docs/EXPERIMENT-SIMULATE.md, "Virtual participants"; docs/EXPERIMENT-SIMULATE.md). It parses its
// options and calls the experiment library; it writes nothing but through the server's API, and
// labels everything it prints as simulated.
#include <cstdio>
#include <memory>

#include "cli/command.h"
#include "experiment/simulate/simulate.h"

namespace plavis::cli {

void AddSimulateCommand(CLI::App& app) {
  auto options = std::make_shared<experiment::SimulationOptions>();
  auto* s = app.add_subcommand(
      "simulate",
      "SIMULATED participants: virtual people (ids sim-*) who take the experiment served by "
      "plavis serve through its HTTP API, answering from a perceptual model (FLMP)");
  s->add_option("--server", options->server_url, "The server, http://HOST:PORT")->required();
  s->add_option("--participants", options->participants, "Number of virtual participants")
      ->capture_default_str();
  s->add_option("--seed", options->seed, "Seed of their traits and answers")->capture_default_str();
  s->add_option("--concurrency", options->concurrency, "Participants answering at the same time")
      ->capture_default_str();
  s->add_option("--language", options->language,
                "Language asked at creation (default: the "
                "design's)");
  s->add_option("--pace", options->pace,
                "0: answer at once (load test); 1: wait the drawn presentation + response time")
      ->capture_default_str();
  s->add_option("--max-retries", options->max_retries,
                "Retries of a call on network errors, timeouts, 5xx, 408, 429")
      ->capture_default_str();
  s->add_flag("--keep-alive", options->keep_alive,
              "One persistent connection per participant, as browsers keep");
  s->add_flag("--fetch-media", options->fetch_media,
              "Fetch the page's assets and every stimulus as the page does, timed");
  s->callback([options] {
    const experiment::SimulationSummary summary = experiment::RunSimulation(*options);
    std::fputs(experiment::FormatSummary(*options, summary).c_str(), stdout);
    std::fflush(stdout);
  });
}

}  // namespace plavis::cli
