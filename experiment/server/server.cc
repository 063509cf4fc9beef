#include "experiment/server/server.h"

#include <fcntl.h>
#include <httplib.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <functional>

#include "core/error.h"
#include "experiment/server/connection.h"

namespace plavis::experiment {
namespace {

using core::Json;

void SendJson(httplib::Response& res, int status, const Json& body) {
  res.status = status;
  // Invalid UTF-8 (a percent-decoded path echoed in a message) is replaced, never thrown: this
  // also runs inside httplib's error handler, where an exception would end the process.
  res.set_content(body.dump(-1, ' ', false, Json::error_handler_t::replace), "application/json");
}

void SendError(httplib::Response& res, int status, const std::string& message) {
  SendJson(res, status, Json{{"error", message}});
}

/// Writes an API answer: its JSON body, or none (a null body: 204).
void Send(httplib::Response& res, const ApiAnswer& answer) {
  if (answer.json.is_null()) {
    res.status = answer.status;
    return;
  }
  SendJson(res, answer.status, answer.json);
}

/// Writes a non-JSON answer, its body moved rather than copied (httplib 0.11's set_content takes
/// a const reference only): what set_content does to a response without a Content-Type yet.
void SendContent(httplib::Response& res, ContentAnswer answer) {
  res.body = std::move(answer.body);
  res.set_header("Content-Type", answer.content_type);
}

/// Runs `answer` (which fills `res`), turning every failure into a JSON error: ApiError with
/// its status and headers, InputError 400, anything else 500 (logged on stderr). The server
/// never dies of a request.
template <typename F>
void Guarded(const httplib::Request& req, httplib::Response& res, F answer) {
  try {
    answer();
  } catch (const ApiError& e) {
    for (const auto& [name, value] : e.headers) res.set_header(name, value);
    SendError(res, e.status, e.message);
  } catch (const core::InputError& e) {
    SendError(res, 400, e.what());
  } catch (const Json::exception& e) {
    // A value the client sent that JSON cannot hold or convert (1e999, a huge integer):
    // the client's fault, never a 500.
    SendError(res, 400, std::string("malformed JSON value: ") + e.what());
  } catch (const StoreUnavailable& e) {
    // The disk is full or failing: nothing was stored, and the page retries.
    std::fprintf(stderr, "plavis serve: %s %s: store unavailable: %s\n", req.method.c_str(),
                 req.path.c_str(), e.what());
    res.set_header("Retry-After", "5");
    SendError(res, 503,
              std::string("the store cannot write (nothing was stored; retry): ") + e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plavis serve: %s %s: internal error: %s\n", req.method.c_str(),
                 req.path.c_str(), e.what());
    SendError(res, 500, std::string("internal error: ") + e.what());
  }
}

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

/// Checks how a request frames its body, before any of it is read (the pre-routing handler):
/// only GET, HEAD and POST (405); a Content-Length of digits, one value (400), at most
/// `max_body` (413 at once, whatever the client sends after); Transfer-Encoding chunked only
/// (501), not with a Content-Length (400: the two framings disagree); no multipart body (415).
/// A POST with neither header has an empty body (RFC 9112 6.3; httplib would read until the
/// client closes): it is given "Content-Length: 0". A GET or HEAD with a body, which httplib
/// does not read, closes its connection after the response.
void CheckFraming(const httplib::Request& req, std::size_t max_body) {
  if (req.method != "GET" && req.method != "HEAD" && req.method != "POST")
    throw ApiError(405, "method " + req.method + " not allowed (GET, HEAD, POST)");
  const bool chunked = req.has_header("Transfer-Encoding");
  const std::size_t lengths = req.get_header_value_count("Content-Length");
  if (chunked) {
    if (!EqualsIgnoringCase(req.get_header_value("Transfer-Encoding"), "chunked") ||
        req.get_header_value_count("Transfer-Encoding") != 1)
      throw ApiError(501, "Transfer-Encoding '" + req.get_header_value("Transfer-Encoding") +
                              "' not supported (chunked only)");
    if (lengths > 0)
      throw ApiError(400, "both Transfer-Encoding and Content-Length: one framing only");
  }
  if (lengths > 0) {
    const std::string value = req.get_header_value("Content-Length");
    for (std::size_t k = 1; k < lengths; ++k)
      if (req.get_header_value("Content-Length", k) != value)
        throw ApiError(400, "Content-Length given twice with different values");
    if (value.empty() || value.size() > 18 ||
        value.find_first_not_of("0123456789") != std::string::npos)
      throw ApiError(
          400, "Content-Length: expected a number of bytes, got '" + value.substr(0, 32) + "'");
    if (std::stoull(value) > max_body)
      throw ApiError(413, "request body of " + value + " bytes larger than the limit of " +
                              std::to_string(max_body) + " bytes");
  }
  if (req.method != "POST") {
    if (chunked || (lengths > 0 && req.get_header_value("Content-Length") != "0"))
      CloseConnectionAfterResponse(req);
    return;
  }
  if (req.is_multipart_form_data())
    throw ApiError(415, "multipart bodies not accepted: send application/json");
  if (!chunked && lengths == 0) HandledRequest(req).headers.emplace("Content-Length", "0");
}

/// A POST handler that reads its own body, through httplib's content reader, at most
/// `max_body` bytes however it is framed: past the limit it stops reading and answers 413;
/// a body that does not arrive whole (timeout, bad chunk framing) is 400. Either way the
/// connection closes after the response. Then `handler` runs with the body.
using BodyHandler =
    std::function<void(const httplib::Request&, std::string body, httplib::Response&)>;
httplib::Server::HandlerWithContentReader WithBody(std::size_t max_body, BodyHandler handler) {
  return [max_body, handler](const httplib::Request& req, httplib::Response& res,
                             const httplib::ContentReader& reader) {
    std::string body;
    bool too_long = false;
    const bool whole = reader([&](const char* data, std::size_t n) {
      if (body.size() + n > max_body) {
        too_long = true;
        return false;
      }
      body.append(data, n);
      return true;
    });
    if (!whole) {
      CloseConnectionAfterResponse(req);
      if (too_long)
        SendError(res, 413,
                  "request body larger than the limit of " + std::to_string(max_body) + " bytes");
      else if (res.status == 415)
        SendError(res, 415, "unsupported Content-Encoding");
      else
        SendError(res, 400,
                  "incomplete or malformed request body (chunk framing, or it did "
                  "not arrive in time)");
      return;
    }
    handler(req, std::move(body), res);
  };
}

/// What the API reads of a request: the Authorization header, `body`, the query's language.
ApiRequest RequestOf(const httplib::Request& req, std::string body = {}) {
  ApiRequest request;
  request.authorization = req.get_header_value("Authorization");
  request.body = std::move(body);
  if (req.has_param("language")) request.language = req.get_param_value("language");
  return request;
}

/// A GET route answered by `route` (ApiRequest → ApiAnswer).
template <typename Route>
httplib::Server::Handler JsonGet(Route route) {
  return [route](const httplib::Request& req, httplib::Response& res) {
    Guarded(req, res, [&] { Send(res, route(RequestOf(req))); });
  };
}

/// A POST route answered by `route` once the body is read (WithBody).
template <typename Route>
httplib::Server::HandlerWithContentReader JsonPost(std::size_t max_body, Route route) {
  return WithBody(max_body,
                  [route](const httplib::Request& req, std::string body, httplib::Response& res) {
                    Guarded(req, res, [&] { Send(res, route(RequestOf(req, std::move(body)))); });
                  });
}

/// The server's connection settings, and the checks and JSON errors that come before routing.
void ConfigureHttp(httplib::Server& s, const ServerOptions& options) {
  s.set_payload_max_length(options.max_body_bytes);
  // The parked connections' idle deadline is limits.keep_alive (connection.cc); httplib's own
  // value only goes into the responses' "Keep-Alive: timeout=N" header, which must say the same.
  s.set_keep_alive_timeout(options.keep_alive_s);
  s.set_keep_alive_max_count(1000);
  // SO_REUSEADDR only: a restarted server binds at once despite connections in TIME_WAIT, but
  // without httplib's default SO_REUSEPORT a second server can never share the port (and the
  // store) with a running one.
  s.set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // Headers and body go out in separate writes: without TCP_NODELAY, Nagle's algorithm and the
  // client's delayed ACK add ~40 ms to every answer (measured: submit median 44 ms without,
  // 0.6 ms with; docs/EXPERIMENT.md).
  s.set_tcp_nodelay(true);
  const std::size_t max_body = options.max_body_bytes;
  // Every request's framing is checked before anything of its body is read (CheckFraming).
  s.set_pre_routing_handler([max_body](const httplib::Request& req, httplib::Response& res) {
    try {
      CheckFraming(req, max_body);
    } catch (const ApiError& e) {
      if (e.status == 405) res.set_header("Allow", "GET, HEAD, POST");
      SendError(res, e.status, e.message);
      CloseConnectionAfterResponse(req);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  // "Expect: 100-continue" is answered before routing: refuse an announced body over the
  // limit there, so that the client never sends it.
  s.set_expect_100_continue_handler(
      [max_body](const httplib::Request& req, httplib::Response& res) {
        try {
          CheckFraming(req, max_body);
        } catch (const ApiError& e) {
          SendError(res, e.status, e.message);
          CloseConnectionAfterResponse(req);
          return e.status;
        }
        return 100;
      });
  // Every error without a body (404 of an unknown route, 413 of the body limit, 400 of a bad
  // request line) gets a JSON one.
  s.set_error_handler(httplib::Server::HandlerWithResponse(
      [max_body](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        std::string message;
        switch (res.status) {
          case 404:
            message = "not found: " + req.path;
            break;
          case 413:
            message = "request body larger than " + std::to_string(max_body) + " bytes";
            break;
          case 416:
            message = "range not satisfiable";
            break;
          default:
            message = "HTTP " + std::to_string(res.status);
            break;
        }
        SendError(res, res.status, message);
        return httplib::Server::HandlerResponse::Handled;
      }));
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    SendError(res, 500, "internal error");
  });
}

/// The JSON API's routes (the API's methods), and JSON 404s for every other API path.
void AddApiRoutes(httplib::Server& s, ExperimentApi& api, std::size_t max_body) {
  using Request = const ApiRequest&;
  s.Post("/api/participants",
         JsonPost(max_body, [&api](Request r) { return api.CreateParticipant(r); }));
  s.Post("/api/resume", JsonPost(max_body, [&api](Request r) { return api.Resume(r); }));
  s.Get("/api/next", JsonGet([&api](Request r) { return api.Next(r); }));
  s.Post("/api/responses", JsonPost(max_body, [&api](Request r) { return api.SubmitResponse(r); }));
  s.Get("/api/progress", JsonGet([&api](Request r) { return api.Progress(r); }));
  s.Post("/api/events", JsonPost(max_body, [&api](Request r) { return api.AddEvent(r); }));
  s.Get("/api/strings", JsonGet([&api](Request r) { return api.Strings(r); }));
  // The design as the page needs it (no token): GET /api/design, and /api/config (the same).
  s.Get("/api/design", JsonGet([&api](Request) { return api.Design(); }));
  s.Get("/api/config", JsonGet([&api](Request) { return api.Design(); }));
  s.Get("/api/admin/status", JsonGet([&api](Request r) { return api.AdminStatus(r); }));
  s.Get("/api/admin/export", [&api](const httplib::Request& req, httplib::Response& res) {
    Guarded(req, res, [&] { SendContent(res, api.AdminExport(RequestOf(req))); });
  });
  // Any other POST: a JSON 404, its body unread.
  s.Post(".*", httplib::Server::HandlerWithContentReader([](const httplib::Request& req,
                                                            httplib::Response& res,
                                                            const httplib::ContentReader&) {
           CloseConnectionAfterResponse(req);
           SendError(res, 404, "no API route POST " + req.path);
         }));
  // Unknown API routes: a JSON 404 (and not the page).
  s.Get("/api/.*", [](const httplib::Request& req, httplib::Response& res) {
    Guarded(req, res, [&] { throw ApiError(404, "no API route GET " + req.path); });
  });
}

/// Answers GET /stimuli/<path> with the file, cut by the request's satisfiable ranges.
void SendStimulus(const ExperimentApi& api, const httplib::Request& req, httplib::Response& res) {
  StimulusRequest request{req.matches[1].str(), {}};
  for (const auto& [first, last] : req.ranges) request.ranges.push_back({first, last});
  // httplib cuts the answer by the request's ranges after the handler (and answers 206 when the
  // handler leaves the status unset), but 0.11 neither clamps a range's end to the file nor
  // refuses a range starting past the end: it would promise more bytes than the file has. It
  // is given the ranges the API found satisfiable instead, and none for a 416, whose JSON
  // error would be cut too.
  httplib::Request& handled = HandledRequest(req);
  StimulusAnswer answer;
  try {
    answer = api.Stimulus(request);
  } catch (const ApiError& e) {
    if (e.status == 416) handled.ranges.clear();
    throw;
  }
  handled.ranges.clear();
  for (const ByteRange& r : answer.ranges) handled.ranges.emplace_back(r.first, r.last);
  res.set_header("Cache-Control", "no-cache");
  res.set_header("Accept-Ranges", "bytes");
  res.set_content_provider(
      answer.size, answer.content_type,
      [file = answer.file](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        char buffer[64 * 1024];
        const long n = file->ReadAt(offset, buffer, std::min(length, sizeof buffer));
        if (n <= 0) return false;
        return sink.write(buffer, static_cast<std::size_t>(n));
      });
}

/// The page and its assets (compiled in), and the stimulus set's files.
void AddFileRoutes(httplib::Server& s, const ExperimentApi& api) {
  auto page = [](const std::string& key, httplib::Response& res) {
    SendContent(res, ExperimentApi::PageFile(key));
    res.set_header("Cache-Control", "no-cache");
  };
  s.Get("/", [page](const httplib::Request& req, httplib::Response& res) {
    Guarded(req, res, [&] { page("index.html", res); });
  });
  s.Get("/static/(.+)", [page](const httplib::Request& req, httplib::Response& res) {
    Guarded(req, res, [&] { page(req.matches[1].str(), res); });
  });
  s.Get("/stimuli/(.+)", [&api](const httplib::Request& req, httplib::Response& res) {
    Guarded(req, res, [&] { SendStimulus(api, req, res); });
  });
}

}  // namespace

void ServerOptions::Check() const {
  if (host.empty()) throw core::InputError("--host: expected an address such as 127.0.0.1");
  if (port < 0 || port > 65535)
    throw core::InputError("--port: expected 0 … 65535, got " + std::to_string(port));
  if (threads < 1 || threads > 1024)
    throw core::InputError("threads: expected 1 … 1024, got " + std::to_string(threads));
  if (max_body_bytes < 256) throw core::InputError("max_body_bytes: expected at least 256");
  if (preload < 0 || preload > 100) throw core::InputError("preload: expected 0 … 100");
  if (max_head_bytes < 8192) throw core::InputError("max_head_bytes: expected at least 8192");
  if (request_timeout_ms < 100 || request_timeout_ms > 600000)
    throw core::InputError("request_timeout_ms: expected 100 … 600000, got " +
                           std::to_string(request_timeout_ms));
  if (keep_alive_s < 1 || keep_alive_s > 600)
    throw core::InputError("keep_alive_s: expected 1 … 600, got " + std::to_string(keep_alive_s));
}

/// An exclusive flock(2) on <dir>/store.sqlite.lock, held while the server runs (released by
/// the kernel when the process dies, even by SIGKILL). The file holds the holder's pid, for the
/// message of a second server.
struct ExperimentServer::FolderLock {
  explicit FolderLock(const std::filesystem::path& dir) : path(dir / "store.sqlite.lock") {
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw core::InputError(path.string() +
                             ": cannot create the lock of the store: " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      char holder[32] = {0};
      const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
      ::close(fd);
      if (error != EWOULDBLOCK)
        throw core::InputError(path.string() + ": cannot lock the store: " + std::strerror(error));
      std::string pid = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "?";
      pid.erase(pid.find_last_not_of(" \n") + 1);
      throw core::InputError((dir / "store.sqlite").string() +
                             " is in use by another plavis serve (process " + pid + ", holding " +
                             path.string() +
                             "): one server per experiment folder; stop the other one first");
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
      // The lock holds without the pid; only the second server's message lacks it.
    }
  }
  ~FolderLock() { ::close(fd); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  std::filesystem::path path;
  int fd = -1;
};

ExperimentServer::ExperimentServer(const std::filesystem::path& experiment_dir,
                                   ServerOptions options)
    : dir_(experiment_dir), options_(std::move(options)) {
  options_.Check();
  const std::filesystem::path design_path = dir_ / "experiment.json";
  ExperimentDesign design = ReadExperimentDesign(design_path);
  StimulusSet set = ReadStimulusSet(dir_ / design.stimulus_set, design.container);
  CheckDesignAgainstSet(design, set, design_path.string());
  lock_ = std::make_unique<FolderLock>(dir_);
  store_ = std::make_unique<Store>(dir_ / "store.sqlite");
  admin_token_ = RandomToken();
  api_ = std::make_unique<ExperimentApi>(std::move(design), std::move(set), *store_,
                                         ApiOptions{admin_token_, options_.preload});

  const OpenFileLimit files = RaiseOpenFileLimit();
  open_files_before_ = files.before;
  open_files_ = files.after;
  const long reserve = 2L * options_.threads + 64;
  max_idle_ = options_.max_idle_connections > 0
                  ? options_.max_idle_connections
                  : static_cast<std::size_t>(std::max(16L, open_files_ - reserve));
  ConnectionLimits limits;
  limits.threads = options_.threads;
  limits.keep_alive = std::chrono::seconds(options_.keep_alive_s);
  limits.max_idle_connections = max_idle_;
  limits.request_timeout = std::chrono::milliseconds(options_.request_timeout_ms);
  // The head, and the body with room for a chunked body's framing (sizes and CRLFs).
  limits.max_request_bytes = options_.max_head_bytes + 2 * options_.max_body_bytes + 4096;
  http_ = std::make_unique<BoundedHttpServer>(limits);
  ConfigureHttp(*http_, options_);
  AddApiRoutes(*http_, *api_, options_.max_body_bytes);
  AddFileRoutes(*http_, *api_);
}

ExperimentServer::~ExperimentServer() {
  if (http_) http_->stop();
}

int ExperimentServer::Bind() {
  int port = options_.port;
  if (port == 0) {
    port = http_->bind_to_any_port(options_.host);
  } else if (!http_->bind_to_port(options_.host, port)) {
    port = -1;
  }
  if (port <= 0)
    throw core::InputError("cannot listen on " + options_.host + ":" +
                           std::to_string(options_.port) +
                           " (address in use, or not an address of this machine)");
  options_.port = port;
  WidenListenBacklog(port);
  return port;
}

void ExperimentServer::WidenListenBacklog(int port) {
  // Debian's compiled cpp-httplib 0.11 listens with a backlog of 5 (CPPHTTPLIB_LISTEN_BACKLOG
  // is fixed when the library is built): a burst of new connections — 100 participants
  // starting at once — overflows the queue and each overflow costs a TCP retransmission
  // (about 1 s) on the client. httplib keeps its socket private, so find it: the listening
  // socket of this process bound to `port`; listen() on it again only raises its backlog.
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    int fd = -1;
    try {
      fd = std::stoi(entry.path().filename().string());
    } catch (const std::exception&) {
      continue;
    }
    int listening = 0;
    socklen_t length = sizeof listening;
    if (getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &length) != 0 || !listening) continue;
    sockaddr_storage address{};
    socklen_t address_length = sizeof address;
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &address_length) != 0) continue;
    int bound = -1;
    if (address.ss_family == AF_INET)
      bound = ntohs(reinterpret_cast<const sockaddr_in*>(&address)->sin_port);
    else if (address.ss_family == AF_INET6)
      bound = ntohs(reinterpret_cast<const sockaddr_in6*>(&address)->sin6_port);
    if (bound == port) ::listen(fd, options_.listen_backlog);
  }
}

void ExperimentServer::Run() { http_->listen_after_bind(); }

void ExperimentServer::Stop() { http_->stop(); }

std::string ExperimentServer::ServeBytes(std::string_view bytes) {
  return static_cast<BoundedHttpServer&>(*http_).ServeBytes(bytes);
}

}  // namespace plavis::experiment
