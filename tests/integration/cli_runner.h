#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace orchard::integration {

class ServerProcess;
class TempDir;

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// A program started in the background with stdout and stderr captured. The
// child gets an empty HOME (so no ~/.config/orchard/token of the machine
// leaks in), no ORCHARD_TOKEN / ORCHARD_SERVER, then `env` on top.
class ChildProgram {
 public:
  ChildProgram(const std::vector<std::string>& argv,
               const std::map<std::string, std::string>& env = {});
  // Kills a child still running.
  ~ChildProgram();
  ChildProgram(const ChildProgram&) = delete;
  ChildProgram& operator=(const ChildProgram&) = delete;

  // Waits for the exit (SIGKILL after `timeout`) and collects the output.
  CliResult Wait(std::chrono::seconds timeout = std::chrono::seconds(180));
  // stderr so far.
  std::string StderrSoFar() const;

 private:
  std::unique_ptr<TempDir> dir_;
  std::string program_;
  pid_t pid_ = -1;
};

// Runs the program `argv[0]` with its arguments to the end (ChildProgram rules).
CliResult RunProgram(const std::vector<std::string>& argv,
                     const std::map<std::string, std::string>& env = {},
                     std::chrono::seconds timeout = std::chrono::seconds(180));

// Runs build/bin/orchard with `args`.
CliResult RunCli(const std::vector<std::string>& args,
                 const std::map<std::string, std::string>& env = {},
                 std::chrono::seconds timeout = std::chrono::seconds(180));

// `args` with --server and --token (the admin token unless `token` is given)
// pointing at `server`, after the orchard binary's path.
std::vector<std::string> CliArgsAgainst(const ServerProcess& server, std::vector<std::string> args,
                                        const std::string& token = "");

// RunCli against `server` (see CliArgsAgainst).
CliResult RunCliAgainst(const ServerProcess& server, std::vector<std::string> args,
                        const std::string& token = "");

// For failure messages: "exit N\nstdout: ...\nstderr: ...".
std::string Describe(const CliResult& r);

}  // namespace orchard::integration
