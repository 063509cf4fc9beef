#pragma once
// The experiment's HTTP API without HTTP (docs/EXPERIMENT.md "HTTP API"): one method per route
// of the contract, a request struct in and an answer struct out, over the design, the stimulus
// set and the durable store. server.cc is the thin cpp-httplib adapter around it: it reads a
// request's body within its limits, passes the Authorization header, the body and the query on
// here, and writes the answer (JSON dumped, files by ranges); it also turns the exceptions below
// into JSON errors {"error": "..."}.
//
// Errors: a method throws ApiError for an answer the contract names (400, 401, 404, 409, 416),
// core::InputError for other bad input (answered 400), a JSON conversion error for a value the
// client sent that JSON cannot hold (400), StoreUnavailable when the disk cannot take a write
// (503, nothing stored), anything else for a bug (500).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/json.h"
#include "experiment/design/experiment_design.h"
#include "experiment/store/store.h"

namespace plavis::experiment {

/// The page's files compiled into the executable (experiment/web, by plavis_embed_files): the
/// bytes of `key` (a path under experiment/web, "index.html", "strings/fr.json"), or nullopt.
std::optional<std::string_view> WebFile(std::string_view key);

/// 128 random bits from /dev/urandom as 32 lowercase hex digits. Throws core::Error when
/// /dev/urandom cannot be read.
std::string RandomToken();

/// True for an ISO 8601 UTC time as the contract writes it, "2026-12-13T16:40:00.123Z" (0 to 9
/// fractional digits), that exists: month 01-12, day within its month (29 February in
/// Gregorian leap years only), hour < 24, minute < 60, second < 60 (no leap second: the page's
/// Date.toISOString never writes one).
bool IsIsoTime(const std::string& s);

/// The Content-Type of a file by its extension (video/mp4, video/webm, audio/wav, text/html, ...;
/// application/octet-stream otherwise).
std::string MimeTypeOf(const std::filesystem::path& path);

/// The file `relative` (as in a URL path, already percent-decoded) under `root`, or nullopt when
/// it is not a regular file inside `root`: ".." and "." segments, empty segments, absolute
/// paths, backslashes, NUL and symbolic links that lead outside are all refused.
std::optional<std::filesystem::path> ResolveInside(const std::filesystem::path& root,
                                                   std::string_view relative);

/// A failure the contract answers with an HTTP status and {"error": message}.
struct ApiError : std::runtime_error {
  ApiError(int status, std::string message,
           std::vector<std::pair<std::string, std::string>> headers = {})
      : std::runtime_error(message),
        status(status),
        message(std::move(message)),
        headers(std::move(headers)) {}
  int status;
  std::string message;
  /// Headers of the error's answer (the Content-Range of a 416).
  std::vector<std::pair<std::string, std::string>> headers;
};

/// What a route of the JSON API reads of an HTTP request.
struct ApiRequest {
  std::string authorization;            ///< the Authorization header ("Bearer <token>"), or empty
  std::string body;                     ///< the whole body (the adapter bounds its size)
  std::optional<std::string> language;  ///< the query's "language" (GET /api/strings)
};

/// An answer of the JSON API: its status and its body (null for 204, which has none).
struct ApiAnswer {
  int status = 200;
  core::Json json;
};

/// An answer that is not JSON: the bytes and their Content-Type (the export, the page's files).
struct ContentAnswer {
  std::string content_type;
  std::string body;
};

/// A byte range of a Range header as RFC 9110 14.1.2 writes it: first-last (last = -1 when
/// open: "bytes=990-"), or the suffix of `last` bytes when first = -1 ("bytes=-500").
struct ByteRange {
  std::int64_t first = -1;
  std::int64_t last = -1;
  bool operator==(const ByteRange&) const = default;
};

/// A file open for reading (RAII for open(2)): a stimulus while an answer streams it.
class OpenFile {
 public:
  /// Opens `path` read-only; is_open() says whether it could.
  explicit OpenFile(const std::filesystem::path& path);
  ~OpenFile();
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  bool is_open() const { return fd_ >= 0; }
  /// Reads at most `n` bytes at `offset` into `buffer` (pread); returns how many, ≤ 0 at the
  /// end of the file or on an error.
  long ReadAt(std::size_t offset, char* buffer, std::size_t n) const;
  /// Reads at most `n` bytes at the file's offset (read(2), for a device such as /dev/urandom).
  long Read(char* buffer, std::size_t n) const;

 private:
  int fd_ = -1;
};

/// GET /stimuli/<path>: the file and, for a Range request, the ranges to answer.
struct StimulusRequest {
  std::string path;               ///< under the set's root, percent-decoded
  std::vector<ByteRange> ranges;  ///< of the Range header; empty = the whole file
};
struct StimulusAnswer {
  std::shared_ptr<const OpenFile> file;
  std::size_t size = 0;  ///< bytes of the file
  std::string content_type;
  /// The request's ranges that the file can satisfy, each clamped to the file (RFC 9110
  /// 14.1.2: "bytes=990-2000" of a 1000-byte file means 990-999), in the request's order;
  /// empty when the request had none.
  std::vector<ByteRange> ranges;
};

struct ApiOptions {
  std::string admin_token;  ///< the bearer token of /api/admin/* (RandomToken at start-up)
  int preload = 3;          ///< stimulus URLs sent ahead in /api/next
};

/// The routes of the contract over an experiment's design, stimulus set and store. Safe to call
/// from many threads at once (the store serialises its writes; the caches have a mutex).
class ExperimentApi {
 public:
  /// `store` must outlive the API. Throws core::Error when a shipped string file is not JSON.
  ExperimentApi(ExperimentDesign design, StimulusSet set, Store& store, ApiOptions options);

  /// POST /api/participants {"language", "simulated", "idempotency_key"} (all optional): 201
  /// and the new participant, or 200 and the one this idempotency key created before.
  ApiAnswer CreateParticipant(const ApiRequest& request);
  /// POST /api/resume {"token"}: the participant with its progress.
  ApiAnswer Resume(const ApiRequest& request);
  /// GET /api/next: the participant's current trial (stimulus, preload, session start, break),
  /// or {"done": true}.
  ApiAnswer Next(const ApiRequest& request);
  /// POST /api/responses: stores the answer to the current trial (200 {"stored", "duplicate"}).
  ApiAnswer SubmitResponse(const ApiRequest& request);
  /// GET /api/progress: {"done", "total", "session"}.
  ApiAnswer Progress(const ApiRequest& request);
  /// POST /api/events {"kind", "detail", "at"}: 204.
  ApiAnswer AddEvent(const ApiRequest& request);
  /// GET /api/strings[?language=]: the participant texts (StringsOf).
  ApiAnswer Strings(const ApiRequest& request) const;
  /// GET /api/design and /api/config: the design as the page needs it (no token).
  ApiAnswer Design() const;
  /// GET /api/admin/status: counts per participant (admin token).
  ApiAnswer AdminStatus(const ApiRequest& request);
  /// GET /api/admin/export: the response log (admin token).
  ContentAnswer AdminExport(const ApiRequest& request);
  /// GET / and /static/<key>: a file of the page compiled in. Throws ApiError 404.
  static ContentAnswer PageFile(const std::string& key);
  /// GET /stimuli/<path>: throws ApiError 404 for a file outside the set or that cannot be
  /// opened, 416 (with its Content-Range "bytes */size") when the request has ranges and the
  /// file satisfies none.
  StimulusAnswer Stimulus(const StimulusRequest& request) const;

  /// The languages a participant may choose: the shipped string files, the design's overrides
  /// and the design's default language, sorted.
  const std::vector<std::string>& languages() const { return languages_; }
  /// The participant texts of `language`: the shipped strings/<language>.json, overridden key
  /// by key by the design's "strings". Throws InputError for an unknown language.
  core::Json StringsOf(const std::string& language) const;
  const ExperimentDesign& design() const { return design_; }
  const StimulusSet& set() const { return set_; }

 private:
  Participant RequireParticipant(const std::string& authorization);
  void RequireAdmin(const std::string& authorization) const;
  std::optional<Participant> Authenticate(const std::string& authorization);
  const std::vector<StoredTrial>& PlanOf(const std::string& participant);
  ResponseInput ResponseInputOf(const core::Json& body) const;
  core::Json ParticipantJson(const Participant& p, bool with_progress);
  core::Json SessionStartJson(const StoredTrial& next, const std::string& language) const;

  ExperimentDesign design_;
  StimulusSet set_;
  Store& store_;
  ApiOptions options_;
  std::vector<std::string> languages_;
  std::mutex cache_mutex_;
  std::map<std::string, Participant> by_token_;
  std::map<std::string, std::vector<StoredTrial>> plans_;
};

}  // namespace plavis::experiment
