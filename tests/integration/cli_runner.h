#pragma once

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace orchard::integration {

class ServerProcess;

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs the program `argv[0]` with its arguments, capturing stdout, stderr and
// the exit code, under the same environment rules as RunCli.
CliResult RunProgram(const std::vector<std::string>& argv,
                     const std::map<std::string, std::string>& env = {},
                     std::chrono::seconds timeout = std::chrono::seconds(180));

// Runs build/bin/orchard with `args`, capturing stdout, stderr and the exit
// code. The child gets an empty HOME (so no ~/.config/orchard/token of the
// machine leaks in), no ORCHARD_TOKEN / ORCHARD_SERVER, then `env` on top.
CliResult RunCli(const std::vector<std::string>& args,
                 const std::map<std::string, std::string>& env = {},
                 std::chrono::seconds timeout = std::chrono::seconds(180));

// RunCli with --server and --token (the admin token unless `token` is given)
// pointing at `server`.
CliResult RunCliAgainst(const ServerProcess& server, std::vector<std::string> args,
                        const std::string& token = "");

// For failure messages: "exit N\nstdout: ...\nstderr: ...".
std::string Describe(const CliResult& r);

}  // namespace orchard::integration
