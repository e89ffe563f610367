#include "client/cli/client_context.h"

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "client/cli/cli_error.h"

namespace orchard::cli {
namespace {

constexpr char kDefaultServer[] = "127.0.0.1:50051";
// Bags are large: let a whole 1 MiB chunk plus framing through.
constexpr int kMaxMessageBytes = 8 << 20;

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

std::string ReadFileOrThrow(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError(std::string("cannot read ") + what + " " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::shared_ptr<grpc::ChannelCredentials> Credentials(const GlobalOptions& o) {
  if (!o.tls && o.ca_cert.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  if (!o.ca_cert.empty()) ssl.pem_root_certs = ReadFileOrThrow(o.ca_cert, "CA certificate");
  return grpc::SslCredentials(ssl);
}

}  // namespace

GlobalOptions DefaultGlobalOptions() {
  GlobalOptions o;
  const char* server = std::getenv("ORCHARD_SERVER");
  o.server = (server != nullptr && *server != '\0') ? server : kDefaultServer;
  return o;
}

std::string ResolveToken(const std::string& flag_value) {
  if (!flag_value.empty()) return Trim(flag_value);
  if (const char* env = std::getenv("ORCHARD_TOKEN"); env != nullptr && *env != '\0') {
    return Trim(env);
  }
  const char* home = std::getenv("HOME");
  if (home == nullptr || *home == '\0') return "";
  std::ifstream in(std::string(home) + "/.config/orchard/token");
  std::string line;
  if (!in || !std::getline(in, line)) return "";
  return Trim(line);
}

ClientContext::ClientContext(const GlobalOptions& options)
    : options_(options), token_(ResolveToken(options.token)) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxMessageBytes);
  args.SetMaxSendMessageSize(kMaxMessageBytes);
  channel_ = grpc::CreateCustomChannel(options_.server, Credentials(options_), args);
}

void ClientContext::AddCredentials(grpc::ClientContext* context) const {
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
}

std::unique_ptr<grpc::ClientContext> ClientContext::Unary() const {
  auto context = std::make_unique<grpc::ClientContext>();
  AddCredentials(context.get());
  if (options_.timeout_s > 0) {
    context->set_deadline(
        std::chrono::system_clock::now() +
        std::chrono::milliseconds(static_cast<int64_t>(options_.timeout_s * 1000.0)));
  }
  return context;
}

std::unique_ptr<grpc::ClientContext> ClientContext::Stream() const {
  auto context = std::make_unique<grpc::ClientContext>();
  AddCredentials(context.get());
  return context;
}

void ClientContext::Check(const grpc::Status& status, std::string_view what) const {
  if (status.ok()) return;
  CliError error = RpcError(status, what, options_.server);
  if (status.error_code() == grpc::StatusCode::UNAUTHENTICATED && token_.empty()) {
    throw CliError(std::string(error.what()) +
                       "; no token given: pass --token, set ORCHARD_TOKEN or write "
                       "~/.config/orchard/token",
                   error.code_name());
  }
  throw error;
}

}  // namespace orchard::cli
