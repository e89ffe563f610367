#include "tests/integration/cli_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/integration/server_process.h"

namespace orchard::integration {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

CliResult RunCli(const std::vector<std::string>& args,
                 const std::map<std::string, std::string>& env, std::chrono::seconds timeout) {
  std::vector<std::string> argv = {OrchardCliPath()};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProgram(argv, env, timeout);
}

CliResult RunProgram(const std::vector<std::string>& program_argv,
                     const std::map<std::string, std::string>& env, std::chrono::seconds timeout) {
  TempDir dir;
  const std::string home = dir.File("home");
  const std::string out_path = dir.File("stdout");
  const std::string err_path = dir.File("stderr");
  mkdir(home.c_str(), 0700);

  std::vector<std::string> argv_strings = program_argv;
  std::vector<char*> argv;
  for (auto& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);

  const int out_fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  const int err_fd = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  CliResult result;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out_fd, STDOUT_FILENO);
    dup2(err_fd, STDERR_FILENO);
    setenv("HOME", home.c_str(), 1);
    unsetenv("ORCHARD_TOKEN");
    unsetenv("ORCHARD_SERVER");
    for (const auto& [key, value] : env) setenv(key.c_str(), value.c_str(), 1);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(out_fd);
  close(err_fd);
  if (pid < 0) {
    result.err = "fork failed";
    return result;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (true) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      result.err = argv_strings[0] + " timed out\n";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = ReadAll(out_path);
  result.err += ReadAll(err_path);
  return result;
}

CliResult RunCliAgainst(const ServerProcess& server, std::vector<std::string> args,
                        const std::string& token) {
  args.insert(args.begin(), {"--server", server.grpc_address(), "--token",
                             token.empty() ? server.admin_token() : token});
  return RunCli(args);
}

std::string Describe(const CliResult& r) {
  return "exit " + std::to_string(r.exit_code) + "\nstdout: " + r.out + "\nstderr: " + r.err;
}

}  // namespace orchard::integration
