#pragma once
// An ExperimentServer on a free loopback port, run in a thread for the duration of a test
// (shared by the server's and the virtual participants' tests).

#include <filesystem>
#include <string>
#include <thread>

#include "experiment/server/server.h"

namespace plavis::testing {

class RunningServer {
 public:
  explicit RunningServer(const std::filesystem::path& dir, int threads = 4)
      : RunningServer(dir, [threads] {
          experiment::ServerOptions o;
          o.threads = threads;
          return o;
        }()) {}
  /// With `options` (its port replaced by 0).
  RunningServer(const std::filesystem::path& dir, experiment::ServerOptions options)
      : server_(dir, [&options] {
          options.port = 0;
          return options;
        }()) {
    port_ = server_.Bind();
    thread_ = std::thread([this] { server_.Run(); });
  }
  ~RunningServer() {
    server_.Stop();
    thread_.join();
  }
  RunningServer(const RunningServer&) = delete;
  RunningServer& operator=(const RunningServer&) = delete;

  experiment::ExperimentServer& server() { return server_; }
  int port() const { return port_; }
  std::string Url() const { return "http://127.0.0.1:" + std::to_string(port_); }

 private:
  experiment::ExperimentServer server_;
  int port_ = 0;
  std::thread thread_;
};

}  // namespace plavis::testing
