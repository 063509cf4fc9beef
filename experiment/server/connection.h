#pragma once
// The connection layer under the experiment server (issue 12, "A slow or lying client ties up a
// worker"): httplib's own per-connection loop reads a request for as long as its client sends a
// byte every read timeout, and a line or a header block of any length. This loop, in place of
// httplib's (Server::process_and_close_socket is virtual), gives every request a deadline and a
// byte budget:
//   - the request line, headers and body must arrive within `request_timeout` of the request's
//     start (for a connection's first request: of its acceptance, so that time spent waiting
//     for a worker counts), but bytes that have already arrived are always read, whatever the
//     time: a connection that waited in the queue with its request complete is served;
//   - a request may not be longer than `max_request_bytes` (head and body together);
//   - a handler can ask for its connection to be closed after its response (a body left
//     unread), and the close then drains what the client is still sending for a moment so the
//     response is not lost to a TCP reset.
// Internal to experiment/server: it includes httplib.h, which server.h does not.

#include <httplib.h>

#include <chrono>
#include <cstddef>

namespace plavis::experiment {

struct ConnectionLimits {
  std::chrono::milliseconds request_timeout{5000};
  std::size_t max_request_bytes = 64 * 1024;
  /// How long a drained connection is read from before it is closed.
  std::chrono::milliseconds linger{200};
  /// At most this much is drained (a client sending a huge body is cut sooner).
  std::size_t max_linger_bytes = 256 * 1024;
};

/// An httplib::Server whose connections are served by the bounded loop above.
class BoundedHttpServer : public httplib::Server {
 public:
  explicit BoundedHttpServer(ConnectionLimits limits) : limits_(limits) {}

 private:
  bool process_and_close_socket(socket_t sock) override;
  ConnectionLimits limits_;
};

/// A thread pool of `threads` workers that records, for each connection, when it was accepted
/// (the start of its first request's deadline). Owned by httplib (Server::new_task_queue).
httplib::TaskQueue* NewStampingThreadPool(int threads);

/// Asks that the connection of the request being handled on this thread be closed after the
/// response (its body was not read, or not whole): the response says "Connection: close". The
/// Request is httplib's own non-const object, passed to handlers as const.
void CloseConnectionAfterResponse(const httplib::Request& req);

}  // namespace plavis::experiment
