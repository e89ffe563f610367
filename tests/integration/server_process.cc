#include "tests/integration/server_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <httplib.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace orchard::integration {
namespace {

using std::chrono::steady_clock;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

int DecodeWaitStatus(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string pattern =
      std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/orchard-it-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("mkdtemp failed: " + std::string(std::strerror(errno)));
  }
  path_ = pattern;
}

TempDir::~TempDir() {
  if (std::getenv("ORCHARD_KEEP_TEST_DIRS") != nullptr) return;
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string OrchardServerPath() { return ORCHARDD_PATH; }
std::string OrchardCliPath() { return ORCHARD_CLI_PATH; }

int UnusedPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    close(fd);
    return 1;
  }
  const int port = ntohs(addr.sin_port);
  close(fd);
  return port;
}

ServerProcess::ServerProcess(std::vector<std::string> extra_args)
    : data_dir_(root_.File("data")), extra_args_(std::move(extra_args)) {
  std::filesystem::create_directories(data_dir_);
}

ServerProcess::~ServerProcess() {
  if (running()) Kill();
}

absl::Status ServerProcess::Start() {
  if (running()) return absl::FailedPreconditionError("orchardd is already running");
  grpc_address_.clear();
  http_address_.clear();
  log_path_ = root_.File("orchardd." + std::to_string(++runs_) + ".log");
  std::vector<std::string> args = {OrchardServerPath(),
                                   "--data-dir",
                                   data_dir_,
                                   "--grpc-addr",
                                   "127.0.0.1:" + std::to_string(grpc_port_),
                                   "--http-addr",
                                   "127.0.0.1:0"};
  args.insert(args.end(), extra_args_.begin(), extra_args_.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const int log_fd = open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) return absl::InternalError("cannot create " + log_path_);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(log_fd);
    return absl::InternalError("fork failed");
  }
  if (pid == 0) {
    // The server must not outlive a crashed test.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    dup2(log_fd, STDOUT_FILENO);
    dup2(log_fd, STDERR_FILENO);
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(log_fd);
  pid_ = pid;
  if (auto s = WaitListening(std::chrono::seconds(60)); !s.ok()) return s;
  if (auto s = WaitReady(std::chrono::seconds(60)); !s.ok()) return s;
  const std::string token_path = data_dir_ + "/admin.token";
  const auto deadline = steady_clock::now() + std::chrono::seconds(10);
  while (!std::filesystem::exists(token_path) && steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  admin_token_ = Trim(ReadAll(token_path));
  if (admin_token_.empty()) {
    return absl::InternalError("orchardd wrote no " + token_path + "; log:\n" + Log());
  }
  return absl::OkStatus();
}

bool ServerProcess::Reap(int* exit_code) {
  if (!running()) return true;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    *exit_code = DecodeWaitStatus(status);
    pid_ = -1;
    return true;
  }
  return false;
}

absl::Status ServerProcess::WaitListening(std::chrono::seconds timeout) {
  static const std::regex kGrpc(R"(grpc listening on (\S+))");
  static const std::regex kHttp(R"(http listening on (\S+))");
  const auto deadline = steady_clock::now() + timeout;
  while (steady_clock::now() < deadline) {
    const std::string log = Log();
    std::smatch m;
    if (grpc_address_.empty() && std::regex_search(log, m, kGrpc)) grpc_address_ = m[1];
    if (http_address_.empty() && std::regex_search(log, m, kHttp)) http_address_ = m[1];
    if (!grpc_address_.empty() && !http_address_.empty()) return absl::OkStatus();
    int code = 0;
    if (Reap(&code)) {
      return absl::InternalError("orchardd exited with " + std::to_string(code) +
                                 " before listening; log:\n" + log);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return absl::DeadlineExceededError("orchardd printed no listening lines; log:\n" + Log());
}

absl::Status ServerProcess::WaitReady(std::chrono::seconds timeout) {
  httplib::Client client(http_host(), http_port());
  client.set_connection_timeout(1, 0);
  client.set_read_timeout(2, 0);
  const auto deadline = steady_clock::now() + timeout;
  while (steady_clock::now() < deadline) {
    if (auto res = client.Get("/readyz"); res && res->status == 200) return absl::OkStatus();
    int code = 0;
    if (Reap(&code)) {
      return absl::InternalError("orchardd exited with " + std::to_string(code) +
                                 " before ready; log:\n" + Log());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return absl::DeadlineExceededError("orchardd never answered /readyz 200; log:\n" + Log());
}

int ServerProcess::Terminate(std::chrono::seconds timeout) {
  if (!running()) return -1;
  kill(pid_, SIGTERM);
  const auto deadline = steady_clock::now() + timeout;
  int code = -1;
  while (steady_clock::now() < deadline) {
    if (Reap(&code)) return code;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  Kill();
  return -1;
}

void ServerProcess::Kill() {
  if (!running()) return;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
}

absl::Status ServerProcess::Restart() {
  if (running()) {
    const int code = Terminate();
    if (code != 0) {
      return absl::InternalError("orchardd exited with " + std::to_string(code) +
                                 " on SIGTERM; log:\n" + Log());
    }
  }
  return Start();
}

std::string ServerProcess::http_host() const {
  return http_address_.substr(0, http_address_.rfind(':'));
}

int ServerProcess::http_port() const {
  return std::atoi(http_address_.substr(http_address_.rfind(':') + 1).c_str());
}

std::string ServerProcess::Log() const { return ReadAll(log_path_); }

std::shared_ptr<grpc::Channel> ServerProcess::Channel() const {
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(8 << 20);
  args.SetMaxReceiveMessageSize(8 << 20);
  // A fresh channel per call site: no sharing of a dead connection across a restart.
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel(grpc_address_, grpc::InsecureChannelCredentials(), args);
}

}  // namespace orchard::integration
