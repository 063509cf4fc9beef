#include "experiment/server/api.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <regex>

#include "core/error.h"

namespace plavis::experiment {
namespace {

using core::Json;

Json ParseBody(const std::string& text) {
  Json body;
  try {
    body = Json::parse(text);
  } catch (const Json::exception& e) {
    // parse_error, and out_of_range for a number a double cannot hold (1e999).
    throw ApiError(400, std::string("malformed JSON: ") + e.what());
  }
  if (!body.is_object()) throw ApiError(400, "expected a JSON object");
  return body;
}

std::string StringField(const Json& body, const char* key, bool required) {
  if (!body.contains(key) || body[key].is_null()) {
    if (required) throw ApiError(400, std::string("'") + key + "': missing");
    return {};
  }
  if (!body[key].is_string()) throw ApiError(400, std::string("'") + key + "': expected a string");
  return body[key].get<std::string>();
}

std::optional<double> NumberField(const Json& body, const char* key) {
  if (!body.contains(key) || body[key].is_null()) return std::nullopt;
  if (!body[key].is_number())
    throw ApiError(400, std::string("'") + key + "': expected a number or null");
  const double x = body[key].get<double>();
  if (!std::isfinite(x) || x < 0 || x > 1e9)
    throw ApiError(400, std::string("'") + key + "': expected a time in ms in 0 … 1e9");
  return x;
}

std::string TimeField(const Json& body, const char* key) {
  const std::string s = StringField(body, key, false);
  if (!s.empty() && !IsIsoTime(s))
    throw ApiError(400, std::string("'") + key +
                            "': expected an ISO 8601 UTC time such as 2026-12-13T16:40:00.123Z "
                            "(a real date and time: month 01-12, day within the month, hour "
                            "< 24, minute and second < 60), got '" +
                            s.substr(0, 64) + "'");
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

/// The ranges of `requested` that a file of `size` bytes satisfies, a range's end clamped to
/// the file (a suffix range stays one: httplib counts it from the end).
std::vector<ByteRange> SatisfiableRanges(const std::vector<ByteRange>& requested,
                                         std::size_t size) {
  std::vector<ByteRange> satisfiable;
  const auto n = static_cast<std::int64_t>(size);
  for (ByteRange r : requested) {
    if (r.first < 0 ? (r.last <= 0 || n == 0) : r.first >= n) continue;
    if (r.first >= 0 && (r.last < 0 || r.last >= n)) r.last = n - 1;
    satisfiable.push_back(r);
  }
  return satisfiable;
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

OpenFile::OpenFile(const std::filesystem::path& path)
    : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {}

OpenFile::~OpenFile() {
  if (fd_ >= 0) ::close(fd_);
}

long OpenFile::ReadAt(std::size_t offset, char* buffer, std::size_t n) const {
  return static_cast<long>(::pread(fd_, buffer, n, static_cast<off_t>(offset)));
}

long OpenFile::Read(char* buffer, std::size_t n) const {
  return static_cast<long>(::read(fd_, buffer, n));
}

std::string RandomToken() {
  const OpenFile urandom("/dev/urandom");
  if (!urandom.is_open()) throw core::Error("cannot open /dev/urandom for a token");
  char bytes[16];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const long n = urandom.Read(bytes + got, sizeof bytes - got);
    if (n <= 0) throw core::Error("cannot read 16 bytes from /dev/urandom");
    got += static_cast<std::size_t>(n);
  }
  std::string hex;
  for (const char c : bytes) {
    const auto b = static_cast<unsigned char>(c);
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

// ---- the API ---------------------------------------------------------------------------------

ExperimentApi::ExperimentApi(ExperimentDesign design, StimulusSet set, Store& store,
                             ApiOptions options)
    : design_(std::move(design)),
      set_(std::move(set)),
      store_(store),
      options_(std::move(options)) {
  for (const char* shipped : {"fr", "en"})
    if (WebFile(std::string("strings/") + shipped + ".json")) languages_.push_back(shipped);
  for (const auto& [lang, table] : design_.strings.items()) languages_.push_back(lang);
  languages_.push_back(design_.language);
  std::sort(languages_.begin(), languages_.end());
  languages_.erase(std::unique(languages_.begin(), languages_.end()), languages_.end());
}

Json ExperimentApi::StringsOf(const std::string& language) const {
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

std::optional<Participant> ExperimentApi::Authenticate(const std::string& authorization) {
  const std::string token = BearerToken(authorization);
  if (!IsToken(token)) return std::nullopt;
  {
    std::lock_guard lock(cache_mutex_);
    const auto it = by_token_.find(token);
    if (it != by_token_.end()) return it->second;
  }
  std::optional<Participant> p = store_.FindByToken(token);
  if (p) {
    std::lock_guard lock(cache_mutex_);
    by_token_[token] = *p;
  }
  return p;
}

Participant ExperimentApi::RequireParticipant(const std::string& authorization) {
  const std::optional<Participant> p = Authenticate(authorization);
  if (!p) throw ApiError(401, "missing or wrong participant token (Authorization: Bearer ...)");
  return *p;
}

void ExperimentApi::RequireAdmin(const std::string& authorization) const {
  if (!ConstantTimeEqual(BearerToken(authorization), options_.admin_token))
    throw ApiError(401, "missing or wrong admin token (printed by plavis serve at start-up)");
}

const std::vector<StoredTrial>& ExperimentApi::PlanOf(const std::string& participant) {
  {
    std::lock_guard lock(cache_mutex_);
    const auto it = plans_.find(participant);
    if (it != plans_.end()) return it->second;
  }
  std::vector<StoredTrial> plan = store_.Plan(participant);  // immutable once created
  std::lock_guard lock(cache_mutex_);
  return plans_.emplace(participant, std::move(plan)).first->second;
}

Json ExperimentApi::ParticipantJson(const Participant& p, bool with_progress) {
  Json j = {{"participant", p.id}, {"token", p.token}, {"language", p.language}};
  if (p.simulated) j["simulated"] = true;
  Json buttons = Json::array();
  for (const auto& b : design_.responses) buttons.push_back(ResponseButtonJson(b));
  j["responses"] = buttons;
  if (with_progress) {
    const ProgressCount c = store_.Progress(p.id);
    j["progress"] = {{"done", c.done}, {"total", c.total}};
  }
  return j;
}

ApiAnswer ExperimentApi::CreateParticipant(const ApiRequest& request) {
  const Json body = request.body.empty() ? Json::object() : ParseBody(request.body);
  std::string language = StringField(body, "language", false);
  if (language.empty()) language = design_.language;
  StringsOf(language);  // throws 400 for an unknown language
  bool simulated = false;
  if (body.contains("simulated")) {
    if (!body["simulated"].is_boolean()) throw ApiError(400, "'simulated': expected true or false");
    simulated = body["simulated"].get<bool>();
  }
  // The page's key for this creation: a retry with the same key gets the same participant (200)
  // and makes no second one. As secret as the token it returns.
  const std::string key = StringField(body, "idempotency_key", false);
  static const std::regex key_pattern("[A-Za-z0-9_-]{16,64}");
  if (!key.empty() && !std::regex_match(key, key_pattern))
    throw ApiError(400,
                   "'idempotency_key': expected 16 to 64 letters, digits, '-' or '_' (a random "
                   "value drawn once per page)");
  bool created = false;
  const Participant p =
      store_.CreateParticipant(design_, set_, language, simulated, RandomToken(), key, &created);
  if (!created && (p.language != language || p.simulated != simulated))
    throw ApiError(409, "'idempotency_key': already used to create " + p.id + " with language '" +
                            p.language + "'" + (p.simulated ? " (simulated)" : ""));
  return {created ? 201 : 200, ParticipantJson(p, false)};
}

ApiAnswer ExperimentApi::Resume(const ApiRequest& request) {
  const Json body = ParseBody(request.body);
  const std::string token = StringField(body, "token", true);
  const std::optional<Participant> p = Authenticate("Bearer " + token);
  if (!p) throw ApiError(401, "unknown token");
  return {200, ParticipantJson(*p, true)};
}

Json ExperimentApi::SessionStartJson(const StoredTrial& next, const std::string& language) const {
  const SessionSpec& session = design_.sessions.at(next.session_index);
  const Json strings = StringsOf(language);
  auto text = [&](const std::string& key) -> Json {
    if (key.empty() || !strings.contains(key)) return nullptr;
    return strings[key];
  };
  return {{"instructions", text(session.instructions)},
          {"pre_video",
           session.pre_video.empty() ? Json(nullptr) : Json(StimulusUrl(session.pre_video))},
          {"warning", text(session.warning)}};
}

ApiAnswer ExperimentApi::Next(const ApiRequest& request) {
  const Participant p = RequireParticipant(request.authorization);
  const ProgressCount count = store_.Progress(p.id);
  const Json progress = {{"done", count.done}, {"total", count.total}};
  const std::optional<StoredTrial> next = store_.NextTrial(p.id);
  if (!next) return {200, Json{{"done", true}, {"progress", progress}}};
  const std::vector<StoredTrial>& plan = PlanOf(p.id);
  Json preload = Json::array();
  for (int k = 1; k <= options_.preload && next->position + k < static_cast<int>(plan.size()); ++k)
    preload.push_back(StimulusUrl(plan[next->position + k].stimulus.file));
  const Json session_start = next->trial == 0 ? SessionStartJson(*next, p.language) : Json();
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
  return {200, Json{{"done", false},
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
                    {"progress", progress}}};
}

ResponseInput ExperimentApi::ResponseInputOf(const Json& body) const {
  ResponseInput in;
  in.session = StringField(body, "session", true);
  if (!design_.SessionOf(in.session))
    throw ApiError(400, "'session': unknown session '" + in.session + "'");
  if (!body.contains("trial") || !body["trial"].is_number_integer() ||
      body["trial"].get<long long>() < 0 || body["trial"].get<long long>() > 1000000)
    throw ApiError(400, "'trial': expected a non-negative integer");
  in.trial = body["trial"].get<int>();
  in.response = StringField(body, "response", true);
  if (!design_.ButtonOf(in.response)) {
    std::string list;
    for (const auto& b : design_.responses) list += (list.empty() ? "" : " ") + b.label;
    throw ApiError(
        400, "'response': '" + in.response + "' is not a button label (labels: " + list + ")");
  }
  in.rt_ms = NumberField(body, "rt_ms");
  in.rt_first_frame_ms = NumberField(body, "rt_first_frame_ms");
  in.presented_at = TimeField(body, "presented_at");
  in.answered_at = TimeField(body, "answered_at");
  return in;
}

ApiAnswer ExperimentApi::SubmitResponse(const ApiRequest& request) {
  const Participant p = RequireParticipant(request.authorization);
  const ResponseInput in = ResponseInputOf(ParseBody(request.body));
  const std::string trial = in.session + "/" + std::to_string(in.trial);
  switch (store_.Submit(p.id, in, NowIso8601())) {
    case SubmitStatus::kStored:
      return {200, Json{{"stored", true}, {"duplicate", false}}};
    case SubmitStatus::kDuplicate:
      return {200, Json{{"stored", true}, {"duplicate", true}}};
    case SubmitStatus::kConflict:
      throw ApiError(409, "trial " + trial + " was already answered with another response");
    case SubmitStatus::kUnknownTrial:
      throw ApiError(400, "no trial " + std::to_string(in.trial) + " in session '" + in.session +
                              "' of this participant");
    case SubmitStatus::kOutOfOrder:
      throw ApiError(400, "trial " + trial + " is not the current trial (GET /api/next)");
  }
  throw std::logic_error("Store::Submit returned an unknown status");
}

ApiAnswer ExperimentApi::Progress(const ApiRequest& request) {
  const Participant p = RequireParticipant(request.authorization);
  const ProgressCount c = store_.Progress(p.id);
  const std::optional<StoredTrial> next = store_.NextTrial(p.id);
  return {200, Json{{"done", c.done},
                    {"total", c.total},
                    {"session", next ? Json(next->session) : Json(nullptr)}}};
}

ApiAnswer ExperimentApi::AddEvent(const ApiRequest& request) {
  const Participant p = RequireParticipant(request.authorization);
  const Json body = ParseBody(request.body);
  const std::string kind = StringField(body, "kind", true);
  static const std::regex kind_pattern("[a-z_]{1,32}");
  if (!std::regex_match(kind, kind_pattern))
    throw ApiError(400, "'kind': expected 1 to 32 letters a-z or '_'");
  const std::string detail =
      body.contains("detail") && !body["detail"].is_null()
          ? (body["detail"].is_string() ? body["detail"].get<std::string>() : body["detail"].dump())
          : std::string();
  store_.AddEvent(p.id, kind, detail, TimeField(body, "at"), NowIso8601());
  return {204, nullptr};
}

ApiAnswer ExperimentApi::Strings(const ApiRequest& request) const {
  return {200, StringsOf(request.language.value_or(design_.language))};
}

ApiAnswer ExperimentApi::Design() const {
  Json buttons = Json::array();
  for (const auto& b : design_.responses) buttons.push_back(ResponseButtonJson(b));
  Json sessions = Json::array();
  for (const auto& x : design_.sessions) sessions.push_back(x.name);
  return {200, Json{{"name", design_.name},
                    {"language", design_.language},
                    {"languages", languages_},
                    {"responses", buttons},
                    {"break_every", design_.break_every},
                    {"sessions", sessions}}};
}

ApiAnswer ExperimentApi::AdminStatus(const ApiRequest& request) {
  RequireAdmin(request.authorization);
  Json per = Json::array();
  for (const Participant& p : store_.Participants()) {
    const ProgressCount c = store_.Progress(p.id);
    per.push_back({{"participant", p.id},
                   {"language", p.language},
                   {"simulated", p.simulated},
                   {"created_at", p.created_at},
                   {"done", c.done},
                   {"total", c.total}});
  }
  return {200, Json{{"participants", per.size()},
                    {"responses", store_.ResponseCount()},
                    {"events", store_.EventCount()},
                    {"per_participant", per}}};
}

ContentAnswer ExperimentApi::AdminExport(const ApiRequest& request) {
  RequireAdmin(request.authorization);
  return {"text/tab-separated-values; charset=utf-8", store_.ExportTsv()};
}

ContentAnswer ExperimentApi::PageFile(const std::string& key) {
  const std::optional<std::string_view> bytes = WebFile(key);
  if (!bytes || key.find("..") != std::string::npos)
    throw ApiError(404, "not found: " + key + " (the page is built from experiment/web)");
  return {MimeTypeOf(key), std::string(*bytes)};
}

StimulusAnswer ExperimentApi::Stimulus(const StimulusRequest& request) const {
  const std::optional<std::filesystem::path> file = ResolveInside(set_.root, request.path);
  if (!file) throw ApiError(404, "no such file in the stimulus set: " + request.path);
  StimulusAnswer answer;
  answer.file = std::make_shared<const OpenFile>(*file);
  if (!answer.file->is_open()) throw ApiError(404, "cannot open " + request.path);
  answer.size = std::filesystem::file_size(*file);
  answer.content_type = MimeTypeOf(*file);
  answer.ranges = SatisfiableRanges(request.ranges, answer.size);
  if (!request.ranges.empty() && answer.ranges.empty())
    throw ApiError(
        416,
        "range not satisfiable: " + request.path + " has " + std::to_string(answer.size) + " bytes",
        {{"Content-Range", "bytes */" + std::to_string(answer.size)}});
  return answer;
}

}  // namespace plavis::experiment
