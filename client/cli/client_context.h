#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <string_view>

namespace orchard::cli {

// The global flags, shared by every command.
struct GlobalOptions {
  // HOST:PORT of orchardd's gRPC port.
  std::string server;
  // Bearer token; empty: ORCHARD_TOKEN, then ~/.config/orchard/token.
  std::string token;
  bool json = false;
  // Per-RPC deadline in seconds (unary calls only, never streams).
  double timeout_s = 30;
  // TLS towards the server; ca_cert empty: the system roots.
  bool tls = false;
  std::string ca_cert;
};

// Defaults that come from the environment: ORCHARD_SERVER or 127.0.0.1:50051.
GlobalOptions DefaultGlobalOptions();

// The token lookup order of INTERFACES.md: explicit flag, ORCHARD_TOKEN,
// ~/.config/orchard/token (first line, whitespace trimmed). Empty when none.
std::string ResolveToken(const std::string& flag_value);

// What every remote command needs: one channel, the token, deadlines, errors.
class ClientContext {
 public:
  explicit ClientContext(const GlobalOptions& options);

  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  const GlobalOptions& options() const { return options_; }

  // A context for a unary RPC: credentials and the --timeout deadline.
  std::unique_ptr<grpc::ClientContext> Unary() const;
  // A context for a streaming RPC: credentials, no deadline.
  std::unique_ptr<grpc::ClientContext> Stream() const;

  // Throws a CliError naming `what` unless `status` is OK.
  void Check(const grpc::Status& status, std::string_view what) const;

 private:
  void AddCredentials(grpc::ClientContext* context) const;

  GlobalOptions options_;
  std::string token_;
  std::shared_ptr<grpc::Channel> channel_;
};

}  // namespace orchard::cli
