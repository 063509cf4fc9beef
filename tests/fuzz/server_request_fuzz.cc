// Fuzz harness: the experiment server's request handling — method, path, headers, body, every
// route — without a socket (ExperimentServer::ServeBytes: the bytes are one connection's input,
// pipelined requests allowed). The experiment is the server tests' small one
// (tests/experiment/small_experiment.h: two sessions, three stimuli each), made once per process
// in the harness's scratch folder (on /dev/shm, so that the store's fsyncs are cheap). A hostile
// request is the client's fault: whatever the bytes, the output must be a sequence of whole
// HTTP/1.1 answers, and none may be a 500.
#include <strings.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "experiment/server/server.h"
#include "tests/experiment/small_experiment.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

plavis::experiment::ExperimentServer& Server() {
  static plavis::experiment::ExperimentServer* server = [] {
    const std::filesystem::path dir = plavis::fuzz::ScratchDir() / "experiment";
    std::filesystem::create_directories(dir);
    plavis::testing::WriteSmallExperiment(dir);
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
