#pragma once
// The connection layer under the experiment server (docs/EXPERIMENT.md, "Connections"). httplib's
// own per-connection loop holds a worker thread for the whole life of a connection: it reads a
// request for as long as its client sends a byte every read timeout, and between requests it waits,
// on its worker, for the next one. This layer, in place of httplib's
// (Server::process_and_close_socket is virtual, and the task queue is Server::new_task_queue),
// changes both:
//
//   - Every request has a deadline and a byte budget ("A slow or lying client ties up a
//     worker"): the request line, headers and body must arrive within `request_timeout` of the
//     request's start (for a connection's first request: of its acceptance, so that time spent
//     waiting for a worker counts), but bytes that have already arrived are always read,
//     whatever the time: a connection that waited in the queue with its request complete is
//     served. A request may not be longer than `max_request_bytes` (head and body together).
//   - A connection holds a worker only while it has a request to serve ("1,000 keep-alive
//     participants"). A connection with nothing to read — just accepted, or idle between two
//     requests as browsers keep them — is parked in an epoll set watched by one thread, and
//     handed back to the worker pool (the back of its queue) when it becomes readable. Parked
//     connections cost a file descriptor and a few hundred bytes, not a thread, so the number of
//     workers bounds the requests served at once, never the browsers connected. A parked
//     connection is closed when its idle deadline passes (the first request's request_timeout
//     from the acceptance, then keep_alive between requests), and when `max_idle_connections`
//     are parked already the one nearest its deadline is closed to make room (a browser opens a
//     new connection for its next request).
//   - A handler can ask for its connection to be closed after its response (a body left
//     unread), and the close then drains what the client is still sending for a moment so the
//     response is not lost to a TCP reset.
// Internal to experiment/server: it includes httplib.h, which server.h does not.

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace plavis::experiment {

struct ConnectionLimits {
  std::chrono::milliseconds request_timeout{5000};
  std::size_t max_request_bytes = 64 * 1024;
  /// How long a drained connection is read from before it is closed.
  std::chrono::milliseconds linger{200};
  /// At most this much is drained (a client sending a huge body is cut sooner).
  std::size_t max_linger_bytes = 256 * 1024;
  /// Worker threads: the requests served at once (parked connections hold none).
  int threads = 64;
  /// A connection idle for this long between two requests is closed.
  std::chrono::milliseconds keep_alive{5000};
  /// Parked (idle) connections kept at most; past it, the one nearest its deadline is closed.
  std::size_t max_idle_connections = 10000;
};

/// An httplib::Server whose connections are served by the bounded loop above, on its own
/// worker pool with the idle connections parked. Set its keep-alive count with httplib's
/// set_keep_alive_max_count; the keep-alive timeout and the workers come from the limits
/// (set_keep_alive_timeout and new_task_queue are not to be used).
class BoundedHttpServer : public httplib::Server {
 public:
  explicit BoundedHttpServer(ConnectionLimits limits);

  /// Connections parked now (idle, holding no worker): for tests and the load benchmark.
  std::size_t idle_connections() const;

  /// Serves `bytes` as the whole input of one connection (requests one after another, as a
  /// keep-alive client pipelines them), with the same request handling, byte budget and
  /// closing rules as a socket's, but without one, and returns every byte the server wrote.
  /// Stops at the end of the bytes, a request that cannot be read, or a response that closes
  /// the connection. For the fuzz harness of the server (tests/fuzz) and tests, on a server
  /// that is not listening.
  std::string ServeBytes(std::string_view bytes);

 private:
  class Scheduler;
  struct Connection;
  bool process_and_close_socket(socket_t sock) override;
  /// Serves the requests `c` has to read now, on the calling worker, then parks or closes it.
  void Serve(std::shared_ptr<Connection> c);

  ConnectionLimits limits_;
  std::atomic<std::size_t> idle_count_{0};
};

/// The request being handled on this thread, as httplib holds it: not const. httplib passes its
/// handlers a const Request, but what it does after a handler returns depends on the request
/// (the ranges it cuts the answer into, whether the connection stays open), and it has no other
/// way to change that. BoundedHttpServer records the request where httplib hands it over
/// mutable (process_request's setup hook) and gives it back here. Throws std::logic_error when
/// `req` is not that request (a handler of another server, or a copy).
httplib::Request& HandledRequest(const httplib::Request& req);

/// Asks that the connection of the request being handled on this thread be closed after the
/// response (its body was not read, or not whole): the response says "Connection: close".
void CloseConnectionAfterResponse(const httplib::Request& req);

/// The process's open-file limit (RLIMIT_NOFILE) before and after RaiseOpenFileLimit.
struct OpenFileLimit {
  long before = 0;
  long after = 0;
};

/// Raises the soft open-file limit to the hard limit (every parked connection is a file
/// descriptor, and Debian's default soft limit is 1024). Never fails: when the limit cannot be
/// changed, after == before.
OpenFileLimit RaiseOpenFileLimit();

}  // namespace plavis::experiment
