// Fuzz harness: the experiment server's request handling — method, path, headers, body, every
// route — without a socket (ExperimentServer::ServeBytes: the bytes are one connection's input,
// pipelined requests allowed). The experiment is a small one made once per process in the
// harness's scratch folder (on /dev/shm, so that the store's fsyncs are cheap): two sessions,
// three stimuli each. A hostile request is the client's fault: whatever the bytes, the output
// must be a sequence of whole HTTP/1.1 answers, and none may be a 500.
#include <strings.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "core/json.h"
#include "experiment/design/design.h"
#include "experiment/server/server.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

using plavis::core::Json;

void WriteExperiment(const std::filesystem::path& dir) {
  const std::filesystem::path set = dir / "stimuli";
  Json files = Json::array();
  for (const char* cond : {"nil", "natural"}) {
    std::filesystem::create_directories(set / cond);
    for (const char* c : {"b", "d", "g"}) {
      const std::string file = std::string(cond) + "/" + cond + "_a" + c + "a.mp4";
      std::ofstream(set / file) << std::string(300, c[0]);
      files.push_back({{"file", file},
                       {"id", std::string(cond) + "_a" + c + "a"},
                       {"condition", cond},
                       {"container", "mp4"},
                       {"vowel", "a"},
                       {"audio_consonant", c},
                       {"video_consonant", c},
                       {"snr_db", 0}});
    }
  }
  std::ofstream(set / "manifest.json") << Json{{"files", files}}.dump();
  std::ofstream(set / "crossfade.mp4") << std::string(100, 'x');
  Json d = plavis::experiment::ExperimentOneJson();
  d["sessions"] = Json::array(
      {{{"name", "nil"}, {"condition", "nil"}, {"practice", 1}},
       {{"name", "natural"}, {"condition", "natural"}, {"pre_video", "crossfade.mp4"}}});
  d["break_every"] = 2;
  std::ofstream(dir / "experiment.json") << d.dump(2);
}

plavis::experiment::ExperimentServer& Server() {
  static plavis::experiment::ExperimentServer* server = [] {
    const std::filesystem::path dir = plavis::fuzz::ScratchDir() / "experiment";
    std::filesystem::create_directories(dir);
    WriteExperiment(dir);
    plavis::experiment::ServerOptions options;
    options.threads = 1;
    return new plavis::experiment::ExperimentServer(dir, options);
  }();
  return *server;
}

/// The status codes of the responses in `out`, read one after another by their
/// Content-Length (every answer of this server has one; an answer to HEAD has no body); -1
/// when `out` is not such a sequence.
std::vector<int> StatusCodes(const std::string& out) {
  std::vector<int> codes;
  std::size_t at = 0;
  while (at < out.size()) {
    if (out.compare(at, 9, "HTTP/1.1 ") != 0 || at + 12 > out.size()) return {-1};
    codes.push_back(std::atoi(out.substr(at + 9, 3).c_str()));
    const std::size_t head_end = out.find("\r\n\r\n", at);
    if (head_end == std::string::npos) return {-1};
    std::size_t length = 0;
    for (std::size_t line = out.find("\r\n", at) + 2; line < head_end;
         line = out.find("\r\n", line) + 2) {
      if (strncasecmp(out.c_str() + line, "Content-Length:", 15) == 0)
        length = std::strtoull(out.c_str() + line + 15, nullptr, 10);
    }
    // The next answer follows the body, or the head alone (the answer to a HEAD request has
    // the Content-Length of the GET's body but no body).
    const auto starts_answer = [&](std::size_t k) {
      return k == out.size() || (k < out.size() && out.compare(k, 9, "HTTP/1.1 ") == 0);
    };
    if (starts_answer(head_end + 4 + length)) {
      at = head_end + 4 + length;
    } else if (starts_answer(head_end + 4)) {
      at = head_end + 4;
    } else {
      return {-1};
    }
  }
  return codes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string out = Server().ServeBytes(plavis::fuzz::AsText(data, size));
  // The output is a sequence of whole HTTP/1.1 answers, none a 500 Internal Server Error (501
  // is the answer to a method or a transfer coding the server does not implement).
  for (const int code : StatusCodes(out))
    if (code < 100 || code == 500) __builtin_trap();
  return 0;
}
