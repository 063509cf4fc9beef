#pragma once
// The experiment's HTTP server (docs/EXPERIMENT.md "HTTP API"): the participant page, the
// stimuli (MIME types, Range requests) and the JSON API of the contract, on cpp-httplib, over
// the durable store. The routes themselves are ExperimentApi's methods (api.h, no HTTP in
// them); this is the adapter that reads requests into them and writes their answers. Every
// handler answers JSON errors {"error": "..."} and never lets an exception escape: bad input is
// a 4xx, a full or failing disk a 503 (nothing stored), a bug a 500, and the server goes on.
// Every request is bounded before it is read (connection.h, CheckFraming in server.cc): 16 KiB
// bodies however framed, a deadline per request.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/json.h"
#include "experiment/design/experiment_design.h"
#include "experiment/server/api.h"
#include "experiment/store/store.h"

namespace httplib {
class Server;
}

namespace plavis::experiment {

struct ServerOptions {
  std::string host = "127.0.0.1";  ///< loopback unless told otherwise (docs/EXPERIMENT.md)
  int port = 8080;                 ///< 0 = any free port (tests)
  /// Larger bodies get 413, however they are framed (Content-Length or chunked), before they
  /// are read: an announced length at once, a chunked body as soon as it passes the limit.
  std::size_t max_body_bytes = 16 * 1024;
  /// The request line and headers (httplib's own limit is 8 KiB a line, with no limit on their
  /// number): a request may not be longer than max_head_bytes + 2 max_body_bytes + 4 KiB.
  std::size_t max_head_bytes = 64 * 1024;
  /// A request's line, headers and body must arrive within this time of its first byte (of
  /// the connection's acceptance for its first request), or the connection is closed: this
  /// bounds how long a slow client (slowloris) holds a worker. Bytes that have already
  /// arrived are read whatever the time.
  int request_timeout_ms = 5000;
  int preload = 3;  ///< stimulus URLs sent ahead in /api/next
  /// Worker threads: the requests served at once. A connection holds a worker only while it
  /// has a request to read and answer; between requests (keep-alive) it is parked in an epoll
  /// set (connection.h), so this does not bound the browsers connected.
  int threads = 64;
  /// A keep-alive connection idle for this long between two requests is closed.
  int keep_alive_s = 5;
  /// Idle keep-alive connections kept at most (past it, the one nearest its idle deadline is
  /// closed). 0: as many as the open-file limit allows, raised to its hard limit at start:
  /// the limit − 2 × threads − 64 (a worker may hold a stimulus file open; the store, the
  /// listening socket and the standard streams).
  std::size_t max_idle_connections = 0;
  /// Pending connections the kernel queues before accept (Debian's httplib uses 5).
  int listen_backlog = 1024;
  /// Throws InputError naming the option when a value is out of range.
  void Check() const;
};

/// An experiment folder served over HTTP (the contract's experiment folder: experiment.json, the
/// stimulus set it names, store.sqlite created next to them).
class ExperimentServer {
 public:
  /// Reads the design and the stimulus set, checks them against each other, locks the folder
  /// (store.sqlite.lock: one server per experiment folder), opens (or creates) the store and
  /// draws the admin token. Throws InputError naming the file and key, or the process that
  /// holds the lock.
  ExperimentServer(const std::filesystem::path& experiment_dir, ServerOptions options);
  ~ExperimentServer();
  ExperimentServer(const ExperimentServer&) = delete;
  ExperimentServer& operator=(const ExperimentServer&) = delete;

  /// Binds host:port and returns the port (the one chosen when options.port = 0). Throws
  /// InputError when the address cannot be bound.
  int Bind();
  /// Serves until Stop() (from another thread or a signal-handling thread). Needs Bind().
  void Run();
  void Stop();

  /// Serves `bytes` as one connection's input without a socket (BoundedHttpServer::ServeBytes)
  /// and returns the server's answer bytes: the fuzz harness of the request handling.
  std::string ServeBytes(std::string_view bytes);

  const std::string& admin_token() const { return admin_token_; }
  /// The open-file limit as the constructor found and raised it (RLIMIT_NOFILE, soft).
  long open_file_limit_before() const { return open_files_before_; }
  long open_file_limit() const { return open_files_; }
  /// The idle keep-alive connections kept at most (max_idle_connections, or derived).
  std::size_t max_idle_connections() const { return max_idle_; }
  const ExperimentDesign& design() const { return api_->design(); }
  Store& store() { return *store_; }
  /// The routes the server answers (api.h).
  ExperimentApi& api() { return *api_; }

 private:
  void WidenListenBacklog(int port);

  struct FolderLock;
  std::filesystem::path dir_;
  ServerOptions options_;
  std::unique_ptr<FolderLock> lock_;  // before store_: released after it is closed
  std::unique_ptr<Store> store_;
  std::string admin_token_;
  std::unique_ptr<ExperimentApi> api_;  // after store_: closed before it
  long open_files_before_ = 0, open_files_ = 0;
  std::size_t max_idle_ = 0;
  std::unique_ptr<httplib::Server> http_;
};

}  // namespace plavis::experiment
