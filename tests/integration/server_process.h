#pragma once

#include <grpcpp/grpcpp.h>
#include <sys/types.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace orchard::integration {

// A temporary directory (mkdtemp) removed with its contents on destruction,
// unless ORCHARD_KEEP_TEST_DIRS is set.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// The real orchardd, started on 127.0.0.1 port 0 with its own data dir.
// Its stdout and stderr go to a log file (Log()), which Start() reads for the
// "grpc listening on HOST:PORT" and "http listening on HOST:PORT" lines.
class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> extra_args = {});
  // Kills a still-running server (SIGKILL).
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  // Starts orchardd and waits until it listens, /readyz answers 200 and
  // DIR/admin.token exists.
  absl::Status Start();
  // SIGTERM, then wait; returns the exit code (128+N for a signal N, -1 when
  // it did not exit within `timeout` and had to be killed).
  int Terminate(std::chrono::seconds timeout = std::chrono::seconds(60));
  // SIGKILL and reap.
  void Kill();
  // Terminate() if running, then Start() on the same data dir (new ports).
  absl::Status Restart();

  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  const std::string& data_dir() const { return data_dir_; }
  const std::string& grpc_address() const { return grpc_address_; }
  const std::string& http_address() const { return http_address_; }
  std::string http_host() const;
  int http_port() const;
  const std::string& admin_token() const { return admin_token_; }
  // stdout+stderr of the current (or last) run.
  std::string Log() const;

  std::shared_ptr<grpc::Channel> Channel() const;
  // A fixed gRPC port for the next Start() (0: any free port), so clients can
  // reconnect to the same address across a restart.
  void set_grpc_port(int port) { grpc_port_ = port; }
  // Extra arguments for the next Start() (e.g. to drop a testing flag).
  void set_extra_args(std::vector<std::string> args) { extra_args_ = std::move(args); }

 private:
  absl::Status WaitListening(std::chrono::seconds timeout);
  absl::Status WaitReady(std::chrono::seconds timeout);
  // Reaps the child if it has exited; true when it has.
  bool Reap(int* exit_code);

  TempDir root_;
  std::string data_dir_;
  std::vector<std::string> extra_args_;
  std::string log_path_;
  int runs_ = 0;
  int grpc_port_ = 0;
  pid_t pid_ = -1;
  std::string grpc_address_;
  std::string http_address_;
  std::string admin_token_;
};

// The orchardd and orchard binaries this test was built with.
std::string OrchardServerPath();
std::string OrchardCliPath();

// A 127.0.0.1 port nothing listens on (bound, then closed).
int UnusedPort();

}  // namespace orchard::integration
