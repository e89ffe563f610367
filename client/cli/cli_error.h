#pragma once

#include <grpcpp/support/status.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace orchard::cli {

// Exit statuses of the `orchard` binary.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// An error that ends the command: main prints
// "orchard: error: <message> (<code_name>)" on stderr and exits with exit_code.
class CliError : public std::runtime_error {
 public:
  CliError(const std::string& message, std::string code_name, int exit_code = kExitFailure)
      : std::runtime_error(message), code_name_(std::move(code_name)), exit_code_(exit_code) {}

  const std::string& code_name() const { return code_name_; }
  int exit_code() const { return exit_code_; }

 private:
  std::string code_name_;
  int exit_code_;
};

// "UNAUTHENTICATED", "NOT_FOUND", ... (the google.rpc.Code names).
std::string StatusCodeName(int code);

// A CliError for a failed RPC; `what` names the call ("list jobs"), `server`
// is the address, mentioned when the server could not be reached.
CliError RpcError(const grpc::Status& status, std::string_view what, std::string_view server);

// A usage error (exit status 2).
CliError UsageError(const std::string& message);

}  // namespace orchard::cli
