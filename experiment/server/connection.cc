#include "experiment/server/connection.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <optional>
#include <string>

namespace plavis::experiment {
namespace {

using Clock = std::chrono::steady_clock;

/// When the connection being served on this thread was accepted (set by the stamping pool).
thread_local std::optional<Clock::time_point> t_accepted_at;

/// What handlers tell the connection loop on this thread.
struct ConnectionState {
  bool close = false;
};
thread_local ConnectionState* t_connection = nullptr;

/// poll(2) for `events` until `deadline`; true when ready. A deadline in the past polls once
/// without waiting.
bool PollUntil(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
    if (n > 0) return true;
    if (n == 0) return false;
    if (errno != EINTR) return false;
  }
}

void AddressOf(int fd, bool peer, std::string& ip, int& port) {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  const int r = peer ? ::getpeername(fd, reinterpret_cast<sockaddr*>(&address), &length)
                     : ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  if (r != 0) return;
  char host[NI_MAXHOST], service[NI_MAXSERV];
  if (::getnameinfo(reinterpret_cast<sockaddr*>(&address), length, host, sizeof host, service,
                    sizeof service, NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return;
  ip = host;
  port = std::atoi(service);
}

/// A socket read through a buffer that persists across the requests of a connection, within
/// the current request's deadline and byte budget.
class BoundedStream : public httplib::Stream {
 public:
  BoundedStream(int fd, const ConnectionLimits& limits) : fd_(fd), limits_(limits) {}

  /// Starts a request: its deadline and a fresh byte budget.
  void BeginRequest(Clock::time_point deadline) {
    deadline_ = deadline;
    consumed_ = 0;
  }
  /// Waits for the first byte of the next request until `deadline`, checking `stopping` every
  /// 50 ms. False when the connection idled too long, was closed, or the server stops.
  template <typename Stopping>
  bool WaitForRequest(Clock::time_point deadline, Stopping stopping) {
    if (off_ < len_) return true;
    do {
      const auto slice = std::min(deadline, Clock::now() + std::chrono::milliseconds(50));
      if (PollUntil(fd_, POLLIN, slice)) return true;
    } while (Clock::now() < deadline && !stopping());
    return false;
  }

  bool is_readable() const override { return off_ < len_ || PollUntil(fd_, POLLIN, deadline_); }
  bool is_writable() const override {
    return PollUntil(fd_, POLLOUT, Clock::now() + std::chrono::seconds(5));
  }

  /// Whether a read failed for the deadline, the budget or a socket error: the request is
  /// cut, and the connection with it.
  bool failed() const { return failed_; }

  ssize_t read(char* ptr, std::size_t size) override {
    if (consumed_ >= limits_.max_request_bytes) {  // over the request's budget
      failed_ = true;
      return -1;
    }
    if (off_ == len_) {
      const ssize_t n = Fill();
      if (n <= 0) return n;
    }
    const std::size_t n = std::min({size, len_ - off_, limits_.max_request_bytes - consumed_});
    std::memcpy(ptr, buffer_.data() + off_, n);
    off_ += n;
    consumed_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, std::size_t size) override {
    if (!is_writable()) return -1;
    const ssize_t n = ::send(fd_, ptr, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n >= 0) return n;
    return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -1;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    AddressOf(fd_, true, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    AddressOf(fd_, false, ip, port);
  }
  socket_t socket() const override { return fd_; }

  /// Closes the connection. After a response that left a body unread, the write side is shut
  /// first and what the client still sends is read and dropped for limits.linger, so that the
  /// kernel does not answer it with a reset that could destroy the response in flight.
  void Close(bool drain) {
    if (drain) {
      ::shutdown(fd_, SHUT_WR);
      const auto until = Clock::now() + limits_.linger;
      char sink[4096];
      std::size_t drained = 0;
      ssize_t n = 0;
      while (drained < limits_.max_linger_bytes && PollUntil(fd_, POLLIN, until) &&
             (n = ::recv(fd_, sink, sizeof sink, MSG_DONTWAIT)) > 0)
        drained += static_cast<std::size_t>(n);
    }
    ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
  }

 private:
  /// Refills the buffer: what has arrived at once, else waits until the deadline. −1 on
  /// timeout or error, 0 at the end of the stream.
  ssize_t Fill() {
    for (;;) {
      const ssize_t n = ::recv(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT);
      if (n >= 0) {
        off_ = 0;
        len_ = static_cast<std::size_t>(n);
        return n;
      }
      if (errno == EINTR) continue;
      if ((errno != EAGAIN && errno != EWOULDBLOCK) || !PollUntil(fd_, POLLIN, deadline_)) {
        failed_ = true;  // a socket error, or the request's time is up
        return -1;
      }
    }
  }

  int fd_;
  ConnectionLimits limits_;
  std::array<char, 4096> buffer_{};
  std::size_t off_ = 0, len_ = 0;
  std::size_t consumed_ = 0;
  bool failed_ = false;
  Clock::time_point deadline_ = Clock::now();
};

/// Makes the connection state visible to the handlers run on this thread.
class ScopedConnection {
 public:
  explicit ScopedConnection(ConnectionState* state) { t_connection = state; }
  ~ScopedConnection() { t_connection = nullptr; }
  ScopedConnection(const ScopedConnection&) = delete;
  ScopedConnection& operator=(const ScopedConnection&) = delete;
};

class StampingThreadPool : public httplib::TaskQueue {
 public:
  explicit StampingThreadPool(int threads) : pool_(static_cast<std::size_t>(threads)) {}
  void enqueue(std::function<void()> fn) override {
    pool_.enqueue([fn = std::move(fn), accepted = Clock::now()] {
      t_accepted_at = accepted;
      fn();
      t_accepted_at.reset();
    });
  }
  void shutdown() override { pool_.shutdown(); }

 private:
  httplib::ThreadPool pool_;
};

}  // namespace

bool BoundedHttpServer::process_and_close_socket(socket_t sock) {
  const Clock::time_point accepted = t_accepted_at.value_or(Clock::now());
  BoundedStream stream(sock, limits_);
  ConnectionState state;
  ScopedConnection scoped(&state);
  auto stopping = [this] { return svr_sock_ == INVALID_SOCKET; };
  bool ret = false;
  // The first request's time runs from the acceptance; idling between requests is bounded by
  // the keep-alive timeout, and each later request has request_timeout from its first byte.
  Clock::time_point start_by = accepted + limits_.request_timeout;
  bool first = true;
  for (std::size_t count = keep_alive_max_count_; count > 0 && !stopping(); --count) {
    if (!stream.WaitForRequest(start_by, stopping)) break;
    stream.BeginRequest(first ? accepted + limits_.request_timeout
                              : Clock::now() + limits_.request_timeout);
    first = false;
    bool connection_closed = false;
    ret = process_request(stream, count == 1, connection_closed, nullptr);
    if (!ret || connection_closed || state.close || stream.failed()) break;
    start_by = Clock::now() + std::chrono::seconds(keep_alive_timeout_sec_);
  }
  // Drained only after a refused body: a slow client cut at its deadline is closed at once.
  stream.Close(state.close);
  return ret;
}

httplib::TaskQueue* NewStampingThreadPool(int threads) { return new StampingThreadPool(threads); }

void CloseConnectionAfterResponse(const httplib::Request& req) {
  if (t_connection != nullptr) t_connection->close = true;
  auto& headers = const_cast<httplib::Headers&>(req.headers);
  headers.erase("Connection");
  headers.emplace("Connection", "close");
}

}  // namespace plavis::experiment
