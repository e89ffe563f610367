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

ChildProgram::ChildProgram(const std::vector<std::string>& argv_strings,
                           const std::map<std::string, std::string>& env)
    : dir_(std::make_unique<TempDir>()), program_(argv_strings.at(0)) {
  const std::string home = dir_->File("home");
  mkdir(home.c_str(), 0700);
  std::vector<std::string> args = argv_strings;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const int out_fd =
      open(dir_->File("stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  const int err_fd =
      open(dir_->File("stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  pid_ = fork();
  if (pid_ == 0) {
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
}

ChildProgram::~ChildProgram() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

CliResult ChildProgram::Wait(std::chrono::seconds timeout) {
  CliResult result;
  if (pid_ <= 0) {
    result.err = "could not start " + program_ + "\n";
    return result;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (true) {
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) break;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      result.err = program_ + " timed out\n";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  pid_ = -1;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = ReadAll(dir_->File("stdout"));
  result.err += ReadAll(dir_->File("stderr"));
  return result;
}

std::string ChildProgram::StderrSoFar() const { return ReadAll(dir_->File("stderr")); }

CliResult RunProgram(const std::vector<std::string>& argv,
                     const std::map<std::string, std::string>& env, std::chrono::seconds timeout) {
  return ChildProgram(argv, env).Wait(timeout);
}

CliResult RunCli(const std::vector<std::string>& args,
                 const std::map<std::string, std::string>& env, std::chrono::seconds timeout) {
  std::vector<std::string> argv = {OrchardCliPath()};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProgram(argv, env, timeout);
}

std::vector<std::string> CliArgsAgainst(const ServerProcess& server, std::vector<std::string> args,
                                        const std::string& token) {
  args.insert(args.begin(), {OrchardCliPath(), "--server", server.grpc_address(), "--token",
                             token.empty() ? server.admin_token() : token});
  return args;
}

CliResult RunCliAgainst(const ServerProcess& server, std::vector<std::string> args,
                        const std::string& token) {
  return RunProgram(CliArgsAgainst(server, std::move(args), token));
}

std::string Describe(const CliResult& r) {
  return "exit " + std::to_string(r.exit_code) + "\nstdout: " + r.out + "\nstderr: " + r.err;
}

}  // namespace orchard::integration
