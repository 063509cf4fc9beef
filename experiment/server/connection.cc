#include "experiment/server/connection.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/error.h"

namespace plavis::experiment {
namespace {

using Clock = std::chrono::steady_clock;

/// When the connection being served on this thread was accepted (set by the scheduler around
/// the job of httplib's accept loop).
thread_local std::optional<Clock::time_point> t_accepted_at;

/// What handlers tell the connection loop on this thread, and the request being handled.
struct ConnectionState {
  bool close = false;
  /// The request of process_request, as its setup hook receives it (non-const), until the
  /// next request of the connection replaces it.
  httplib::Request* request = nullptr;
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
  /// Whether a request's bytes are buffered or have arrived (a closed connection is readable:
  /// its end is read by the next request).
  bool Readable() const { return off_ < len_ || PollUntil(fd_, POLLIN, Clock::now()); }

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
    if (fd_ < 0) return;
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
    fd_ = -1;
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

/// process_request's setup hook, which httplib calls with its own (non-const) Request once the
/// request line and headers are read: records it for HandledRequest.
std::function<void(httplib::Request&)> RecordRequest(ConnectionState& state) {
  return [&state](httplib::Request& req) { state.request = &req; };
}

/// A file descriptor closed on destruction (RAII for epoll_create1 and eventfd).
class OwnedFd {
 public:
  explicit OwnedFd(int fd) : fd_(fd) {}
  ~OwnedFd() {
    if (fd_ >= 0) ::close(fd_);
  }
  OwnedFd(const OwnedFd&) = delete;
  OwnedFd& operator=(const OwnedFd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

/// A connection between its requests: its stream (buffer and socket), when it was accepted, when
/// it may be closed for idling, and how many requests it may still make. Closed on destruction.
struct BoundedHttpServer::Connection {
  Connection(int fd, const ConnectionLimits& limits, Clock::time_point accepted_at,
             std::size_t requests)
      : stream(fd, limits), accepted(accepted_at), remaining(requests) {}
  ~Connection() { stream.Close(false); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  BoundedStream stream;
  Clock::time_point accepted;
  Clock::time_point idle_deadline;  ///< after the first request: the keep-alive deadline
  std::size_t remaining;
  bool first = true;
};

/// httplib's task queue for this server: `limits.threads` workers over one FIFO queue of jobs
/// (connections just accepted, parked connections that became readable), and the park: one
/// thread that watches the idle connections with epoll and queues each as a job when it
/// becomes readable, or closes it at its idle deadline.
class BoundedHttpServer::Scheduler : public httplib::TaskQueue {
 public:
  explicit Scheduler(BoundedHttpServer& server)
      : server_(server),
        epoll_(::epoll_create1(EPOLL_CLOEXEC)),
        wake_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {
    if (epoll_.get() < 0 || wake_.get() < 0)
      throw core::Error(std::string("experiment server: epoll/eventfd: ") + std::strerror(errno));
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = kWakeId;
    ::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, wake_.get(), &ev);
    for (int k = 0; k < server_.limits_.threads; ++k) workers_.emplace_back([this] { Work(); });
    watcher_ = std::thread([this] { Watch(); });
  }
  ~Scheduler() override { shutdown(); }
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  /// A connection just accepted, from httplib's accept loop: stamped with its acceptance.
  void enqueue(std::function<void()> fn) override {
    Push([fn = std::move(fn), accepted = Clock::now()] {
      t_accepted_at = accepted;
      fn();
      t_accepted_at.reset();
    });
  }

  /// Closes the parked connections, then lets the workers finish their jobs (which close their
  /// connections: the server is stopping) and joins every thread.
  void shutdown() override {
    {
      std::lock_guard lock(park_mutex_);
      if (stopping_) return;
      stopping_ = true;
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(wake_.get(), &one, sizeof one);
    watcher_.join();
    {
      std::lock_guard lock(jobs_mutex_);
      shut_ = true;
    }
    jobs_ready_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  bool stopping() const {
    std::lock_guard lock(park_mutex_);
    return stopping_;
  }

  /// Parks `c` (taken from the caller) until it is readable or `deadline`. False, with `c`
  /// left to the caller, when the server stops or epoll refuses the socket.
  bool Park(std::shared_ptr<Connection>& c, Clock::time_point deadline) {
    std::shared_ptr<Connection> evicted;  // closed after the lock is released
    std::lock_guard lock(park_mutex_);
    if (stopping_) return false;
    if (parked_.size() >= server_.limits_.max_idle_connections && !by_deadline_.empty())
      evicted = Unpark(by_deadline_.begin()->second);
    const std::uint64_t id = ++last_id_;
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.u64 = id;
    if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, c->stream.socket(), &ev) != 0) return false;
    by_deadline_.emplace(deadline, id);
    parked_.emplace(id, Parked{std::move(c), deadline});
    ++server_.idle_count_;
    return true;
  }

  /// The scheduler whose worker runs on this thread (null elsewhere).
  static thread_local Scheduler* current;

 private:
  static constexpr std::uint64_t kWakeId = 0;
  /// The park's thread wakes at least this often (its deadlines are this precise).
  static constexpr std::chrono::milliseconds kTick{100};

  struct Parked {
    std::shared_ptr<Connection> connection;
    Clock::time_point deadline;
  };

  void Push(std::function<void()> job) {
    {
      std::lock_guard lock(jobs_mutex_);
      jobs_.push_back(std::move(job));
    }
    jobs_ready_.notify_one();
  }

  void Work() {
    current = this;
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock lock(jobs_mutex_);
        jobs_ready_.wait(lock, [this] { return !jobs_.empty() || shut_; });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      job();
    }
  }

  /// Takes connection `id` out of the park (under park_mutex_).
  std::shared_ptr<Connection> Unpark(std::uint64_t id) {
    const auto it = parked_.find(id);
    std::shared_ptr<Connection> c = std::move(it->second.connection);
    ::epoll_ctl(epoll_.get(), EPOLL_CTL_DEL, c->stream.socket(), nullptr);
    by_deadline_.erase({it->second.deadline, id});
    parked_.erase(it);
    --server_.idle_count_;
    return c;
  }

  /// The park's thread: readable connections to the workers, expired ones closed.
  void Watch() {
    std::array<epoll_event, 256> events;
    for (;;) {
      const int n = ::epoll_wait(epoll_.get(), events.data(), static_cast<int>(events.size()),
                                 static_cast<int>(NextTimeout().count()));
      std::vector<std::shared_ptr<Connection>> ready, expired;
      {
        std::lock_guard lock(park_mutex_);
        if (stopping_) break;
        for (int k = 0; k < n; ++k)
          if (events[k].data.u64 != kWakeId && parked_.count(events[k].data.u64) != 0)
            ready.push_back(Unpark(events[k].data.u64));
        const Clock::time_point now = Clock::now();
        while (!by_deadline_.empty() && by_deadline_.begin()->first <= now)
          expired.push_back(Unpark(by_deadline_.begin()->second));
      }
      for (std::shared_ptr<Connection>& c : ready)
        Push([this, c = std::move(c)]() mutable { server_.Serve(std::move(c)); });
    }  // `expired` closes its connections here, outside the lock
    std::map<std::uint64_t, Parked> closing;
    {
      std::lock_guard lock(park_mutex_);
      closing.swap(parked_);
      by_deadline_.clear();
      server_.idle_count_ = 0;
    }
  }

  /// Until the nearest idle deadline, at most kTick.
  std::chrono::milliseconds NextTimeout() const {
    std::lock_guard lock(park_mutex_);
    if (by_deadline_.empty()) return kTick;
    const auto left =
        std::chrono::ceil<std::chrono::milliseconds>(by_deadline_.begin()->first - Clock::now());
    return std::clamp(left, std::chrono::milliseconds(0), kTick);
  }

  BoundedHttpServer& server_;
  OwnedFd epoll_, wake_;
  std::vector<std::thread> workers_;
  std::thread watcher_;

  std::mutex jobs_mutex_;
  std::condition_variable jobs_ready_;
  std::deque<std::function<void()>> jobs_;
  bool shut_ = false;

  mutable std::mutex park_mutex_;
  bool stopping_ = false;
  std::uint64_t last_id_ = kWakeId;
  std::map<std::uint64_t, Parked> parked_;
  std::set<std::pair<Clock::time_point, std::uint64_t>> by_deadline_;
};

thread_local BoundedHttpServer::Scheduler* BoundedHttpServer::Scheduler::current = nullptr;

BoundedHttpServer::BoundedHttpServer(ConnectionLimits limits) : limits_(limits) {
  new_task_queue = [this] { return new Scheduler(*this); };
}

std::size_t BoundedHttpServer::idle_connections() const { return idle_count_; }

bool BoundedHttpServer::process_and_close_socket(socket_t sock) {
  Serve(std::make_shared<Connection>(sock, limits_, t_accepted_at.value_or(Clock::now()),
                                     keep_alive_max_count_));
  return true;
}

void BoundedHttpServer::Serve(std::shared_ptr<Connection> c) {
  ConnectionState state;
  ScopedConnection scoped(&state);
  Scheduler* const scheduler = Scheduler::current;
  auto stopping = [this, scheduler] {
    return svr_sock_ == INVALID_SOCKET || (scheduler != nullptr && scheduler->stopping());
  };
  while (c->remaining > 0 && !stopping()) {
    // The first request's time runs from the acceptance; idling between requests is bounded by
    // the keep-alive timeout, and each later request has request_timeout from its first byte.
    const Clock::time_point idle_deadline =
        c->first ? c->accepted + limits_.request_timeout : c->idle_deadline;
    if (!c->stream.Readable()) {
      // Nothing to read: the worker is given back, the connection parked until it is.
      if (Clock::now() >= idle_deadline || scheduler == nullptr) break;
      if (scheduler->Park(c, idle_deadline)) return;
      break;
    }
    c->stream.BeginRequest(c->first ? c->accepted + limits_.request_timeout
                                    : Clock::now() + limits_.request_timeout);
    c->first = false;
    bool connection_closed = false;
    const bool ok =
        process_request(c->stream, c->remaining == 1, connection_closed, RecordRequest(state));
    state.request = nullptr;
    --c->remaining;
    if (!ok || connection_closed || state.close || c->stream.failed()) break;
    c->idle_deadline = Clock::now() + limits_.keep_alive;
  }
  // Drained only after a refused body: a slow client cut at its deadline is closed at once.
  c->stream.Close(state.close);
}

namespace {

/// One connection's input in memory and what the server writes back: the stream under
/// BoundedHttpServer::ServeBytes, with the socket stream's byte budget per request.
class MemoryStream : public httplib::Stream {
 public:
  MemoryStream(std::string_view in, std::size_t max_request_bytes)
      : in_(in), max_request_bytes_(max_request_bytes) {}

  void BeginRequest() { consumed_ = 0; }
  bool Readable() const { return off_ < in_.size(); }
  bool failed() const { return failed_; }
  std::string& output() { return out_; }

  bool is_readable() const override { return Readable(); }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, std::size_t size) override {
    if (consumed_ >= max_request_bytes_) {  // over the request's budget
      failed_ = true;
      return -1;
    }
    const std::size_t n = std::min({size, in_.size() - off_, max_request_bytes_ - consumed_});
    std::memcpy(ptr, in_.data() + off_, n);
    off_ += n;
    consumed_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, std::size_t size) override {
    out_.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 0;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 0;
  }
  socket_t socket() const override { return INVALID_SOCKET; }

 private:
  std::string_view in_;
  std::size_t off_ = 0;
  std::size_t max_request_bytes_;
  std::size_t consumed_ = 0;
  bool failed_ = false;
  std::string out_;
};

}  // namespace

std::string BoundedHttpServer::ServeBytes(std::string_view bytes) {
  // httplib writes a content provider's body (the stimuli) only while its server "is not
  // shutting down", which it tells by a listening socket: a server that does not listen gets
  // a placeholder descriptor for the time of the call.
  int placeholder = -1;
  if (svr_sock_ == INVALID_SOCKET) {
    placeholder = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    svr_sock_ = placeholder;
  }
  struct Restore {
    BoundedHttpServer* self;
    int fd;
    ~Restore() {
      if (fd < 0) return;
      self->svr_sock_ = INVALID_SOCKET;
      ::close(fd);
    }
  } restore{this, placeholder};
  MemoryStream stream(bytes, limits_.max_request_bytes);
  ConnectionState state;
  ScopedConnection scoped(&state);
  // As Serve does for a socket, without the deadlines (the bytes are all there).
  for (std::size_t remaining = static_cast<std::size_t>(keep_alive_max_count_);
       remaining > 0 && stream.Readable(); --remaining) {
    stream.BeginRequest();
    bool connection_closed = false;
    const bool ok =
        process_request(stream, remaining == 1, connection_closed, RecordRequest(state));
    state.request = nullptr;
    if (!ok || connection_closed || state.close || stream.failed()) break;
  }
  return std::move(stream.output());
}

httplib::Request& HandledRequest(const httplib::Request& req) {
  if (t_connection == nullptr || t_connection->request != &req)
    throw std::logic_error("HandledRequest: not the request being handled on this thread");
  return *t_connection->request;
}

void CloseConnectionAfterResponse(const httplib::Request& req) {
  httplib::Headers& headers = HandledRequest(req).headers;
  t_connection->close = true;
  headers.erase("Connection");
  headers.emplace("Connection", "close");
}

OpenFileLimit RaiseOpenFileLimit() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0) return {};
  OpenFileLimit out{static_cast<long>(limit.rlim_cur), static_cast<long>(limit.rlim_cur)};
  // An infinite hard limit still stops at the kernel's nr_open (1,048,576 by default).
  const rlim_t target = limit.rlim_max == RLIM_INFINITY ? rlim_t{1} << 20 : limit.rlim_max;
  if (limit.rlim_cur != RLIM_INFINITY && limit.rlim_cur < target) {
    rlimit raised = limit;
    raised.rlim_cur = target;
    if (::setrlimit(RLIMIT_NOFILE, &raised) == 0) out.after = static_cast<long>(target);
  }
  return out;
}

}  // namespace plavis::experiment
