// `plavis serve`, `plavis export` and `plavis experiment init`: the experiment runner
// (docs/EXPERIMENT.md) (docs/EXPERIMENT.md). Each command parses its options and calls the
// experiment library.
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "cli/command.h"
#include "core/atomic_output.h"
#include "core/error.h"
#include "experiment/design/experiment_design.h"
#include "experiment/design/experiment_init.h"
#include "experiment/server/server.h"
#include "experiment/store/store.h"

namespace plavis::cli {
namespace {

namespace fs = std::filesystem;

// ---- serve ----------------------------------------------------------------------------------

struct ServeArgs {
  std::string dir;
  experiment::ServerOptions options;
};

void RunServe(const ServeArgs& args) {
  // SIGINT / SIGTERM stop the server cleanly: blocked here (inherited by the server's threads)
  // and received by one thread with sigwait, which calls Stop() outside any signal handler.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  experiment::ExperimentServer server(args.dir, args.options);
  const int port = server.Bind();
  std::fprintf(stderr, "plavis serve: %s: %zu participants, %d responses stored in %s\n",
               server.design().name.c_str(), server.store().Participants().size(),
               server.store().ResponseCount(), (fs::path(args.dir) / "store.sqlite").c_str());
  if (!experiment::WebFile("index.html"))
    std::fprintf(stderr,
                 "plavis serve: warning: this executable holds no participant page "
                 "(experiment/web/index.html was missing at build time): GET / answers 404\n");
  const std::string raised =
      server.open_file_limit() != server.open_file_limit_before()
          ? ", raised from " + std::to_string(server.open_file_limit_before())
          : std::string();
  std::fprintf(stderr,
               "plavis serve: %d workers; idle keep-alive connections parked, at most %zu "
               "(open-file limit %ld%s)\n",
               args.options.threads, server.max_idle_connections(), server.open_file_limit(),
               raised.c_str());
  std::fprintf(stderr, "plavis serve: listening on http://%s:%d/\n", args.options.host.c_str(),
               port);
  std::fprintf(stderr, "plavis serve: admin token: %s\n", server.admin_token().c_str());
  std::fflush(stderr);

  std::atomic<bool> signalled = false, returned = false;
  std::thread stopper([&server, &signalled, &returned, signals] {
    int received = 0;
    sigwait(&signals, &received);
    signalled = true;
    // Stop() before Run() has started listening would be lost: repeat until Run() returns.
    while (!returned) {
      server.Stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  server.Run();
  returned = true;
  // Run() returns after Stop(), or when the listening socket failed: then wake the stopper.
  if (!signalled) pthread_kill(stopper.native_handle(), SIGTERM);
  stopper.join();
  const experiment::CommitCounts commits = server.store().commit_counts();
  std::fprintf(stderr,
               "plavis serve: stopped; %d responses stored; %lld writes (answers, creations, "
               "events) in %lld commits\n",
               server.store().ResponseCount(), static_cast<long long>(commits.writes),
               static_cast<long long>(commits.commits));
}

// ---- export ---------------------------------------------------------------------------------

struct ExportArgs {
  std::string dir;
  std::string out;
};

void RunExport(const ExportArgs& args) {
  const fs::path db = fs::path(args.dir) / "store.sqlite";
  if (!fs::is_regular_file(db))
    throw core::InputError(db.string() +
                           ": no store (it is created by plavis serve on its first start)");
  core::PrepareOutputParent(args.out);
  experiment::Store store(db);
  experiment::ExportResponseLog(store, args.out);
  std::fprintf(stderr, "wrote %s: %d responses of %zu participants\n", args.out.c_str(),
               store.ResponseCount(), store.Participants().size());
}

// ---- experiment init ------------------------------------------------------------------------

void RunInit(const experiment::ExperimentInitOptions& options) {
  const experiment::ExperimentInit init = experiment::InitExperiment(options);
  std::fprintf(stderr, "wrote %s: %s, %zu stimuli of %s\n", init.design_path.c_str(),
               init.design.name.c_str(), init.set.stimuli.size(), init.set.root.c_str());
}

}  // namespace

void AddExperimentCommands(CLI::App& app) {
  auto serve = std::make_shared<ServeArgs>();
  auto* s = app.add_subcommand(
      "serve",
      "Serve an experiment folder to participants (page, stimuli, JSON API, SQLite store)");
  s->add_option("EXPERIMENT_DIR", serve->dir, "Folder with experiment.json and its stimulus set")
      ->required()
      ->check(CLI::ExistingDirectory);
  s->add_option("--host", serve->options.host, "Address to bind (loopback unless told otherwise)")
      ->capture_default_str();
  s->add_option("--port", serve->options.port, "Port (0 = any free port, printed at start-up)")
      ->capture_default_str();
  s->add_option("--threads", serve->options.threads,
                "Worker threads: requests served at once (idle keep-alive connections hold none)")
      ->capture_default_str();
  s->callback([serve] { RunServe(*serve); });

  auto exp = std::make_shared<ExportArgs>();
  auto* e = app.add_subcommand("export",
                               "Write an experiment's response log (the input of "
                               "plavis analyze log)");
  e->add_option("EXPERIMENT_DIR", exp->dir, "Folder served by plavis serve")
      ->required()
      ->check(CLI::ExistingDirectory);
  e->add_option("--out", exp->out, "Response log to write (TSV)")->required();
  e->callback([exp] { RunExport(*exp); });

  auto* experiment = app.add_subcommand("experiment", "Experiment folders");
  experiment->require_subcommand(1);
  auto init = std::make_shared<experiment::ExperimentInitOptions>();
  auto* i = experiment->add_subcommand(
      "init", "Write DIR/experiment.json: the thesis's experiment I or II over a stimulus set");
  i->add_option("DIR", init->dir, "Experiment folder to create or complete")->required();
  i->add_option("--stimuli", init->stimuli, "Stimulus set built by plavis stimuli build")
      ->required();
  i->add_option("--experiment", init->experiment,
                "1: sessions nil, natural, plf; 2: one session mixing --conditions")
      ->capture_default_str();
  i->add_option("--conditions", init->conditions,
                "Experiment 2: the conditions to mix (default: every condition of the set)")
      ->delimiter(',');
  i->add_option("--order", init->order,
                "Session order: fixed (the thesis) | latin_square | williams | permutations")
      ->capture_default_str();
  i->add_option("--break-every", init->break_every, "A break every N trials (0 = none)")
      ->capture_default_str();
  i->add_flag("--force", init->force, "Replace an existing experiment.json");
  i->callback([init] { RunInit(*init); });
}

}  // namespace plavis::cli
