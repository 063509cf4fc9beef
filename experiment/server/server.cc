#include "experiment/server/server.h"

#include <fcntl.h>
#include <httplib.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <regex>

#include "core/error.h"
#include "experiment/server/connection.h"

namespace plavis::experiment {
namespace {

using core::Json;

/// Closes a file descriptor (RAII for open(2)).
struct FdCloser {
  void operator()(const int* fd) const {
    if (fd != nullptr && *fd >= 0) ::close(*fd);
    delete fd;
  }
};
using Fd = std::unique_ptr<int, FdCloser>;

Fd OpenReadOnly(const std::filesystem::path& path) {
  return Fd(new int(::open(path.c_str(), O_RDONLY | O_CLOEXEC)));
}

void SendJson(httplib::Response& res, int status, const Json& body) {
  res.status = status;
  // Invalid UTF-8 (a percent-decoded path echoed in a message) is replaced, never thrown: this
  // also runs inside httplib's error handler, where an exception would end the process.
  res.set_content(body.dump(-1, ' ', false, Json::error_handler_t::replace), "application/json");
}

void SendError(httplib::Response& res, int status, const std::string& message) {
  SendJson(res, status, Json{{"error", message}});
}

/// An HTTP status with a message, thrown inside a handler and answered as JSON.
struct HttpError {
  int status;
  std::string message;
};

/// Runs a handler, turning every failure into a JSON error: HttpError as is, InputError 400,
/// anything else 500 (logged on stderr). The server never dies of a request.
template <typename F>
auto Guard(F f) {
  return [f](const httplib::Request& req, httplib::Response& res) {
    try {
      f(req, res);
    } catch (const HttpError& e) {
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
  };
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
    throw HttpError{405, "method " + req.method + " not allowed (GET, HEAD, POST)"};
  const bool chunked = req.has_header("Transfer-Encoding");
  const std::size_t lengths = req.get_header_value_count("Content-Length");
  if (chunked) {
    if (!EqualsIgnoringCase(req.get_header_value("Transfer-Encoding"), "chunked") ||
        req.get_header_value_count("Transfer-Encoding") != 1)
      throw HttpError{501, "Transfer-Encoding '" + req.get_header_value("Transfer-Encoding") +
                               "' not supported (chunked only)"};
    if (lengths > 0)
      throw HttpError{400, "both Transfer-Encoding and Content-Length: one framing only"};
  }
  if (lengths > 0) {
    const std::string value = req.get_header_value("Content-Length");
    for (std::size_t k = 1; k < lengths; ++k)
      if (req.get_header_value("Content-Length", k) != value)
        throw HttpError{400, "Content-Length given twice with different values"};
    if (value.empty() || value.size() > 18 ||
        value.find_first_not_of("0123456789") != std::string::npos)
      throw HttpError{
          400, "Content-Length: expected a number of bytes, got '" + value.substr(0, 32) + "'"};
    if (std::stoull(value) > max_body)
      throw HttpError{413, "request body of " + value + " bytes larger than the limit of " +
                               std::to_string(max_body) + " bytes"};
  }
  if (req.method != "POST") {
    if (chunked || (lengths > 0 && req.get_header_value("Content-Length") != "0"))
      CloseConnectionAfterResponse(req);
    return;
  }
  if (req.is_multipart_form_data())
    throw HttpError{415, "multipart bodies not accepted: send application/json"};
  if (!chunked && lengths == 0)
    const_cast<httplib::Headers&>(req.headers).emplace("Content-Length", "0");
}

/// A POST handler that reads its own body, through httplib's content reader, at most
/// `max_body` bytes however it is framed: past the limit it stops reading and answers 413;
/// a body that does not arrive whole (timeout, bad chunk framing) is 400. Either way the
/// connection closes after the response. Then `handler` runs with the body in req.body.
httplib::Server::HandlerWithContentReader WithBody(std::size_t max_body,
                                                   httplib::Server::Handler handler) {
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
    const_cast<std::string&>(req.body) = std::move(body);
    handler(req, res);
  };
}

Json ParseBody(const httplib::Request& req) {
  Json body;
  try {
    body = Json::parse(req.body);
  } catch (const Json::exception& e) {
    // parse_error, and out_of_range for a number a double cannot hold (1e999).
    throw HttpError{400, std::string("malformed JSON: ") + e.what()};
  }
  if (!body.is_object()) throw HttpError{400, "expected a JSON object"};
  return body;
}

std::string StringField(const Json& body, const char* key, bool required) {
  if (!body.contains(key) || body[key].is_null()) {
    if (required) throw HttpError{400, std::string("'") + key + "': missing"};
    return {};
  }
  if (!body[key].is_string()) throw HttpError{400, std::string("'") + key + "': expected a string"};
  return body[key].get<std::string>();
}

std::optional<double> NumberField(const Json& body, const char* key) {
  if (!body.contains(key) || body[key].is_null()) return std::nullopt;
  if (!body[key].is_number())
    throw HttpError{400, std::string("'") + key + "': expected a number or null"};
  const double x = body[key].get<double>();
  if (!std::isfinite(x) || x < 0 || x > 1e9)
    throw HttpError{400, std::string("'") + key + "': expected a time in ms in 0 … 1e9"};
  return x;
}

}  // namespace

bool IsIsoTime(const std::string& s) {
  static const std::regex pattern(R"((\d{4})-(\d\d)-(\d\d)T(\d\d):(\d\d):(\d\d)(\.\d{1,9})?Z)");
  std::smatch m;
  if (!std::regex_match(s, m, pattern)) return false;
  const int year = std::stoi(m[1]), month = std::stoi(m[2]), day = std::stoi(m[3]);
  const int hour = std::stoi(m[4]), minute = std::stoi(m[5]), second = std::stoi(m[6]);
  if (month < 1 || month > 12 || day < 1) return false;
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  static const int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (day > days[month - 1] + (month == 2 && leap ? 1 : 0)) return false;
  // No leap second (:60): the page's clock (Date.toISOString) never writes one.
  return hour < 24 && minute < 60 && second < 60;
}

namespace {

std::string TimeField(const Json& body, const char* key) {
  const std::string s = StringField(body, key, false);
  if (!s.empty() && !IsIsoTime(s))
    throw HttpError{400, std::string("'") + key +
                             "': expected an ISO 8601 UTC time such as 2026-12-13T16:40:00.123Z "
                             "(a real date and time: month 01-12, day within the month, hour "
                             "< 24, minute and second < 60), got '" +
                             s.substr(0, 64) + "'"};
  return s;
}

/// Percent-encodes a relative path for a URL, keeping '/' (RFC 3986 unreserved characters
/// as they are).
std::string UrlPath(std::string_view path) {
  std::string out;
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == '/') {
      out += static_cast<char>(c);
    } else {
      char buffer[4];
      std::snprintf(buffer, sizeof buffer, "%%%02X", c);
      out += buffer;
    }
  }
  return out;
}

std::string StimulusUrl(std::string_view file) { return "/stimuli/" + UrlPath(file); }

bool ConstantTimeEqual(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

/// The token of "Authorization: Bearer <token>", or empty.
std::string BearerToken(const std::string& header) {
  const std::string prefix = "Bearer ";
  if (header.size() <= prefix.size() || header.compare(0, prefix.size(), prefix) != 0) return {};
  return header.substr(prefix.size());
}

bool IsToken(const std::string& t) {
  return t.size() == 32 && std::all_of(t.begin(), t.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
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

std::string RandomToken() {
  const Fd fd = OpenReadOnly("/dev/urandom");
  if (*fd < 0) throw core::Error("cannot open /dev/urandom for a token");
  unsigned char bytes[16];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = ::read(*fd, bytes + got, sizeof bytes - got);
    if (n <= 0) throw core::Error("cannot read 16 bytes from /dev/urandom");
    got += static_cast<std::size_t>(n);
  }
  std::string hex;
  for (unsigned char b : bytes) {
    const char* digits = "0123456789abcdef";
    hex += digits[b >> 4];
    hex += digits[b & 15];
  }
  return hex;
}

std::string MimeTypeOf(const std::filesystem::path& path) {
  static const std::map<std::string, std::string> types = {
      {".mp4", "video/mp4"},
      {".webm", "video/webm"},
      {".wav", "audio/wav"},
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".svg", "image/svg+xml"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".tsv", "text/tab-separated-values; charset=utf-8"},
      {".woff2", "font/woff2"}};
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  const auto it = types.find(ext);
  return it != types.end() ? it->second : "application/octet-stream";
}

std::optional<std::filesystem::path> ResolveInside(const std::filesystem::path& root,
                                                   std::string_view relative) {
  if (relative.empty() || relative.front() == '/' ||
      relative.find('\\') != std::string_view::npos ||
      relative.find('\0') != std::string_view::npos)
    return std::nullopt;
  std::size_t start = 0;
  while (start <= relative.size()) {
    const std::size_t end = std::min(relative.find('/', start), relative.size());
    const std::string_view segment = relative.substr(start, end - start);
    if (segment.empty() || segment == "." || segment == "..") return std::nullopt;
    start = end + 1;
  }
  std::error_code ec;
  const std::filesystem::path base = std::filesystem::canonical(root, ec);
  if (ec) return std::nullopt;
  const std::filesystem::path file = std::filesystem::canonical(base / std::string(relative), ec);
  if (ec) return std::nullopt;
  // Inside the root after resolving symbolic links.
  const std::string b = base.string() + "/";
  if (file.string().compare(0, b.size(), b) != 0) return std::nullopt;
  if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
  return file;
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
  design_ = ReadExperimentDesign(design_path);
  set_ = ReadStimulusSet(dir_ / design_.stimulus_set, design_.container);
  CheckDesignAgainstSet(design_, set_, design_path.string());
  lock_ = std::make_unique<FolderLock>(dir_);
  store_ = std::make_unique<Store>(dir_ / "store.sqlite");
  admin_token_ = RandomToken();

  for (const char* shipped : {"fr", "en"})
    if (WebFile(std::string("strings/") + shipped + ".json")) languages_.push_back(shipped);
  for (const auto& [lang, table] : design_.strings.items()) languages_.push_back(lang);
  languages_.push_back(design_.language);
  std::sort(languages_.begin(), languages_.end());
  languages_.erase(std::unique(languages_.begin(), languages_.end()), languages_.end());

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
  Routes();
}

ExperimentServer::~ExperimentServer() {
  if (http_) http_->stop();
}

Json ExperimentServer::Strings(const std::string& language) const {
  if (std::find(languages_.begin(), languages_.end(), language) == languages_.end()) {
    std::string list;
    for (const auto& l : languages_) list += (list.empty() ? "" : ", ") + l;
    throw core::InputError("unknown language '" + language + "' (languages: " + list + ")");
  }
  Json strings = Json::object();
  if (const auto shipped = WebFile("strings/" + language + ".json")) {
    try {
      strings = Json::parse(*shipped);
    } catch (const Json::parse_error& e) {
      throw core::Error("experiment/web/strings/" + language + ".json: " + e.what());
    }
  }
  if (design_.strings.contains(language))
    for (const auto& [k, v] : design_.strings[language].items()) strings[k] = v;
  return strings;
}

std::optional<Participant> ExperimentServer::Authenticate(const std::string& authorization) {
  const std::string token = BearerToken(authorization);
  if (!IsToken(token)) return std::nullopt;
  {
    std::lock_guard lock(cache_mutex_);
    const auto it = by_token_.find(token);
    if (it != by_token_.end()) return it->second;
  }
  std::optional<Participant> p = store_->FindByToken(token);
  if (p) {
    std::lock_guard lock(cache_mutex_);
    by_token_[token] = *p;
  }
  return p;
}

const std::vector<StoredTrial>& ExperimentServer::PlanOf(const std::string& participant) {
  {
    std::lock_guard lock(cache_mutex_);
    const auto it = plans_.find(participant);
    if (it != plans_.end()) return it->second;
  }
  std::vector<StoredTrial> plan = store_->Plan(participant);  // immutable once created
  std::lock_guard lock(cache_mutex_);
  return plans_.emplace(participant, std::move(plan)).first->second;
}

Json ExperimentServer::ParticipantJson(const Participant& p, bool with_progress) {
  Json j = {{"participant", p.id}, {"token", p.token}, {"language", p.language}};
  if (p.simulated) j["simulated"] = true;
  Json buttons = Json::array();
  for (const auto& b : design_.responses) buttons.push_back(ResponseButtonJson(b));
  j["responses"] = buttons;
  if (with_progress) {
    const ProgressCount c = store_->Progress(p.id);
    j["progress"] = {{"done", c.done}, {"total", c.total}};
  }
  return j;
}

Json ExperimentServer::NextJson(const Participant& p) {
  const ProgressCount count = store_->Progress(p.id);
  const Json progress = {{"done", count.done}, {"total", count.total}};
  const std::optional<StoredTrial> next = store_->NextTrial(p.id);
  if (!next) return Json{{"done", true}, {"progress", progress}};
  const std::vector<StoredTrial>& plan = PlanOf(p.id);
  const SessionSpec& session = design_.sessions.at(next->session_index);
  Json preload = Json::array();
  for (int k = 1; k <= options_.preload && next->position + k < static_cast<int>(plan.size()); ++k)
    preload.push_back(StimulusUrl(plan[next->position + k].stimulus.file));
  Json session_start = nullptr;
  if (next->trial == 0) {
    const Json strings = Strings(p.language);
    auto text = [&](const std::string& key) -> Json {
      if (key.empty() || !strings.contains(key)) return nullptr;
      return strings[key];
    };
    session_start = {
        {"instructions", text(session.instructions)},
        {"pre_video",
         session.pre_video.empty() ? Json(nullptr) : Json(StimulusUrl(session.pre_video))},
        {"warning", text(session.warning)}};
  }
  // A break before every break_every-th trial of a session (counted within the session, as
  // the page shows it: contract, "Page needs"), and between the blocks of a session.
  const bool new_block = next->position > 0 &&
                         plan[next->position - 1].session_index == next->session_index &&
                         plan[next->position - 1].block != next->block;
  const bool pause = new_block || (design_.break_every > 0 && next->trial > 0 &&
                                   next->trial % design_.break_every == 0);
  // The session's rank in this participant's order.
  int rank = 0;
  for (int k = 1; k <= next->position; ++k)
    rank += plan[k].session_index != plan[k - 1].session_index;
  return Json{{"done", false},
              {"session", next->session},
              {"session_index", rank},
              {"sessions", design_.sessions.size()},
              {"trial", next->trial},
              {"practice", next->practice},
              {"stimulus", next->stimulus.file},
              {"stimulus_url", StimulusUrl(next->stimulus.file)},
              {"preload", preload},
              {"session_start", session_start},
              {"break", pause},
              {"progress", progress}};
}

void ExperimentServer::Routes() {
  httplib::Server& s = *http_;
  s.set_payload_max_length(options_.max_body_bytes);
  // The parked connections' idle deadline is limits.keep_alive (connection.cc); httplib's own
  // value only goes into the responses' "Keep-Alive: timeout=N" header, which must say the same.
  s.set_keep_alive_timeout(options_.keep_alive_s);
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
  // Every request's framing is checked before anything of its body is read (CheckFraming).
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    try {
      CheckFraming(req, options_.max_body_bytes);
    } catch (const HttpError& e) {
      if (e.status == 405) res.set_header("Allow", "GET, HEAD, POST");
      SendError(res, e.status, e.message);
      CloseConnectionAfterResponse(req);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  // "Expect: 100-continue" is answered before routing: refuse an announced body over the
  // limit there, so that the client never sends it.
  s.set_expect_100_continue_handler([this](const httplib::Request& req, httplib::Response& res) {
    try {
      CheckFraming(req, options_.max_body_bytes);
    } catch (const HttpError& e) {
      SendError(res, e.status, e.message);
      CloseConnectionAfterResponse(req);
      return e.status;
    }
    return 100;
  });
  // Every error without a body (404 of an unknown route, 413 of the body limit, 400 of a bad
  // request line) gets a JSON one.
  s.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request& req,
                                                                  httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    std::string message;
    switch (res.status) {
      case 404:
        message = "not found: " + req.path;
        break;
      case 413:
        message = "request body larger than " + std::to_string(options_.max_body_bytes) + " bytes";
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

  auto participant = [this](const httplib::Request& req) {
    const std::optional<Participant> p = Authenticate(req.get_header_value("Authorization"));
    if (!p) throw HttpError{401, "missing or wrong participant token (Authorization: Bearer ...)"};
    return *p;
  };
  auto admin = [this](const httplib::Request& req) {
    if (!ConstantTimeEqual(BearerToken(req.get_header_value("Authorization")), admin_token_))
      throw HttpError{401, "missing or wrong admin token (printed by plavis serve at start-up)"};
  };

  s.Post("/api/participants",
         WithBody(options_.max_body_bytes,
                  Guard([this](const httplib::Request& req, httplib::Response& res) {
                    const Json body = req.body.empty() ? Json::object() : ParseBody(req);
                    std::string language = StringField(body, "language", false);
                    if (language.empty()) language = design_.language;
                    Strings(language);  // throws 400 for an unknown language
                    bool simulated = false;
                    if (body.contains("simulated")) {
                      if (!body["simulated"].is_boolean())
                        throw HttpError{400, "'simulated': expected true or false"};
                      simulated = body["simulated"].get<bool>();
                    }
                    // The page's key for this creation: a retry with the same key gets the same
                    // participant (200) and makes no second one. As secret as the token it returns.
                    const std::string key = StringField(body, "idempotency_key", false);
                    static const std::regex key_pattern("[A-Za-z0-9_-]{16,64}");
                    if (!key.empty() && !std::regex_match(key, key_pattern))
                      throw HttpError{400,
                                      "'idempotency_key': expected 16 to 64 letters, digits, '-' "
                                      "or '_' (a random value drawn once per page)"};
                    bool created = false;
                    const Participant p = store_->CreateParticipant(
                        design_, set_, language, simulated, RandomToken(), key, &created);
                    if (!created && (p.language != language || p.simulated != simulated))
                      throw HttpError{409, "'idempotency_key': already used to create " + p.id +
                                               " with language '" + p.language + "'" +
                                               (p.simulated ? " (simulated)" : "")};
                    SendJson(res, created ? 201 : 200, ParticipantJson(p, false));
                  })));
  s.Post("/api/resume", WithBody(options_.max_body_bytes,
                                 Guard([this](const httplib::Request& req, httplib::Response& res) {
                                   const Json body = ParseBody(req);
                                   const std::string token = StringField(body, "token", true);
                                   const std::optional<Participant> p =
                                       Authenticate("Bearer " + token);
                                   if (!p) throw HttpError{401, "unknown token"};
                                   SendJson(res, 200, ParticipantJson(*p, true));
                                 })));
  s.Get("/api/next",
        Guard([this, participant](const httplib::Request& req, httplib::Response& res) {
          SendJson(res, 200, NextJson(participant(req)));
        }));
  s.Post(
      "/api/responses",
      WithBody(options_.max_body_bytes,
               Guard([this, participant](const httplib::Request& req, httplib::Response& res) {
                 const Participant p = participant(req);
                 const Json body = ParseBody(req);
                 ResponseInput in;
                 in.session = StringField(body, "session", true);
                 if (!design_.SessionOf(in.session))
                   throw HttpError{400, "'session': unknown session '" + in.session + "'"};
                 if (!body.contains("trial") || !body["trial"].is_number_integer() ||
                     body["trial"].get<long long>() < 0 || body["trial"].get<long long>() > 1000000)
                   throw HttpError{400, "'trial': expected a non-negative integer"};
                 in.trial = body["trial"].get<int>();
                 in.response = StringField(body, "response", true);
                 if (!design_.ButtonOf(in.response)) {
                   std::string list;
                   for (const auto& b : design_.responses)
                     list += (list.empty() ? "" : " ") + b.label;
                   throw HttpError{400, "'response': '" + in.response +
                                            "' is not a button label (labels: " + list + ")"};
                 }
                 in.rt_ms = NumberField(body, "rt_ms");
                 in.rt_first_frame_ms = NumberField(body, "rt_first_frame_ms");
                 in.presented_at = TimeField(body, "presented_at");
                 in.answered_at = TimeField(body, "answered_at");
                 switch (store_->Submit(p.id, in, NowIso8601())) {
                   case SubmitStatus::kStored:
                     SendJson(res, 200, Json{{"stored", true}, {"duplicate", false}});
                     return;
                   case SubmitStatus::kDuplicate:
                     SendJson(res, 200, Json{{"stored", true}, {"duplicate", true}});
                     return;
                   case SubmitStatus::kConflict:
                     throw HttpError{409, "trial " + in.session + "/" + std::to_string(in.trial) +
                                              " was already answered with another response"};
                   case SubmitStatus::kUnknownTrial:
                     throw HttpError{400, "no trial " + std::to_string(in.trial) + " in session '" +
                                              in.session + "' of this participant"};
                   case SubmitStatus::kOutOfOrder:
                     throw HttpError{400, "trial " + in.session + "/" + std::to_string(in.trial) +
                                              " is not the current trial (GET /api/next)"};
                 }
               })));
  s.Get("/api/progress",
        Guard([this, participant](const httplib::Request& req, httplib::Response& res) {
          const Participant p = participant(req);
          const ProgressCount c = store_->Progress(p.id);
          const std::optional<StoredTrial> next = store_->NextTrial(p.id);
          SendJson(res, 200,
                   Json{{"done", c.done},
                        {"total", c.total},
                        {"session", next ? Json(next->session) : Json(nullptr)}});
        }));
  s.Post("/api/events",
         WithBody(options_.max_body_bytes,
                  Guard([this, participant](const httplib::Request& req, httplib::Response& res) {
                    const Participant p = participant(req);
                    const Json body = ParseBody(req);
                    const std::string kind = StringField(body, "kind", true);
                    static const std::regex kind_pattern("[a-z_]{1,32}");
                    if (!std::regex_match(kind, kind_pattern))
                      throw HttpError{400, "'kind': expected 1 to 32 letters a-z or '_'"};
                    std::string detail =
                        body.contains("detail") && !body["detail"].is_null()
                            ? (body["detail"].is_string() ? body["detail"].get<std::string>()
                                                          : body["detail"].dump())
                            : std::string();
                    store_->AddEvent(p.id, kind, detail, TimeField(body, "at"), NowIso8601());
                    res.status = 204;
                  })));
  s.Get("/api/strings", Guard([this](const httplib::Request& req, httplib::Response& res) {
          const std::string language =
              req.has_param("language") ? req.get_param_value("language") : design_.language;
          SendJson(res, 200, Strings(language));
        }));
  // The design as the page needs it (no token): GET /api/design, and /api/config (the same).
  const auto design_handler = Guard([this](const httplib::Request&, httplib::Response& res) {
    Json buttons = Json::array();
    for (const auto& b : design_.responses) buttons.push_back(ResponseButtonJson(b));
    Json sessions = Json::array();
    for (const auto& x : design_.sessions) sessions.push_back(x.name);
    SendJson(res, 200,
             Json{{"name", design_.name},
                  {"language", design_.language},
                  {"languages", languages_},
                  {"responses", buttons},
                  {"break_every", design_.break_every},
                  {"sessions", sessions}});
  });
  s.Get("/api/design", design_handler);
  s.Get("/api/config", design_handler);
  s.Get("/api/admin/status",
        Guard([this, admin](const httplib::Request& req, httplib::Response& res) {
          admin(req);
          Json per = Json::array();
          for (const Participant& p : store_->Participants()) {
            const ProgressCount c = store_->Progress(p.id);
            per.push_back({{"participant", p.id},
                           {"language", p.language},
                           {"simulated", p.simulated},
                           {"created_at", p.created_at},
                           {"done", c.done},
                           {"total", c.total}});
          }
          SendJson(res, 200,
                   Json{{"participants", per.size()},
                        {"responses", store_->ResponseCount()},
                        {"events", store_->EventCount()},
                        {"per_participant", per}});
        }));
  s.Get("/api/admin/export",
        Guard([this, admin](const httplib::Request& req, httplib::Response& res) {
          admin(req);
          res.set_content(store_->ExportTsv(), "text/tab-separated-values; charset=utf-8");
        }));
  // Any other POST: a JSON 404, its body unread.
  s.Post(".*", httplib::Server::HandlerWithContentReader([](const httplib::Request& req,
                                                            httplib::Response& res,
                                                            const httplib::ContentReader&) {
           CloseConnectionAfterResponse(req);
           SendError(res, 404, "no API route POST " + req.path);
         }));
  // Unknown API routes: a JSON 404 (and not the page).
  s.Get("/api/.*", Guard([](const httplib::Request& req, httplib::Response&) {
          throw HttpError{404, "no API route GET " + req.path};
        }));

  // The page and its assets, compiled in.
  auto embedded = [](const std::string& key, httplib::Response& res) {
    const std::optional<std::string_view> bytes = WebFile(key);
    if (!bytes || key.find("..") != std::string::npos)
      throw HttpError{404, "not found: " + key + " (the page is built from experiment/web)"};
    res.set_content(bytes->data(), bytes->size(), MimeTypeOf(key));
    res.set_header("Cache-Control", "no-cache");
  };
  s.Get("/", Guard([embedded](const httplib::Request&, httplib::Response& res) {
          embedded("index.html", res);
        }));
  s.Get("/static/(.+)", Guard([embedded](const httplib::Request& req, httplib::Response& res) {
          embedded(req.matches[1].str(), res);
        }));
  // The stimulus set's files, with Range: httplib slices a content provider by the request's
  // ranges and answers 206 itself when the handler leaves the status unset.
  s.Get("/stimuli/(.+)", Guard([this](const httplib::Request& req, httplib::Response& res) {
          const std::string relative = req.matches[1].str();
          const std::optional<std::filesystem::path> file = ResolveInside(set_.root, relative);
          if (!file) throw HttpError{404, "no such file in the stimulus set: " + relative};
          auto fd = std::make_shared<Fd>(OpenReadOnly(*file));
          if (**fd < 0) throw HttpError{404, "cannot open " + relative};
          const std::size_t size = std::filesystem::file_size(*file);
          // httplib 0.11 neither clamps a range's end to the file (RFC 7233 2.1: "bytes=990-2000"
          // of a 1000-byte file means 990-999) nor refuses a range starting past the end; it
          // would promise more bytes than the provider has. The ranges are normalised here; the
          // Request is httplib's own non-const object, passed to handlers as const.
          auto& ranges = const_cast<httplib::Ranges&>(req.ranges);
          httplib::Ranges satisfiable;
          for (auto [first, last] : ranges) {
            const auto n = static_cast<ssize_t>(size);
            if (first < 0 ? (last <= 0 || n == 0) : first >= n) continue;
            if (first >= 0 && (last < 0 || last >= n)) last = n - 1;
            satisfiable.emplace_back(first, last);
          }
          if (!ranges.empty() && satisfiable.empty()) {
            ranges.clear();  // or httplib would apply them to the error's body
            res.set_header("Content-Range", "bytes */" + std::to_string(size));
            throw HttpError{416, "range not satisfiable: " + relative + " has " +
                                     std::to_string(size) + " bytes"};
          }
          ranges = satisfiable;
          res.set_header("Cache-Control", "no-cache");
          res.set_header("Accept-Ranges", "bytes");
          res.set_content_provider(
              size, MimeTypeOf(*file),
              [fd](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                char buffer[64 * 1024];
                const ssize_t n = ::pread(**fd, buffer, std::min(length, sizeof buffer),
                                          static_cast<off_t>(offset));
                if (n <= 0) return false;
                return sink.write(buffer, static_cast<std::size_t>(n));
              });
        }));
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
