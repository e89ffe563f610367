#include "client/cli/cli_error.h"

#include <array>

namespace orchard::cli {

std::string StatusCodeName(int code) {
  // clang-format off
  static constexpr std::array<const char*, 17> kNames = {
      "OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED", "NOT_FOUND",
      "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION",
      "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED", "INTERNAL", "UNAVAILABLE", "DATA_LOSS",
      "UNAUTHENTICATED"};
  // clang-format on
  if (code < 0 || code >= static_cast<int>(kNames.size())) return "CODE_" + std::to_string(code);
  return kNames[code];
}

CliError RpcError(const grpc::Status& status, std::string_view what, std::string_view server) {
  std::string message(what);
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      message += ": cannot reach orchardd at " + std::string(server);
      if (!status.error_message().empty()) message += ": " + status.error_message();
      break;
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      message += ": no answer from " + std::string(server) + " before the deadline (--timeout)";
      break;
    default:
      if (!status.error_message().empty()) message += ": " + status.error_message();
      break;
  }
  return CliError(message, StatusCodeName(status.error_code()));
}

CliError UsageError(const std::string& message) {
  return CliError(message, "INVALID_ARGUMENT", kExitUsage);
}

}  // namespace orchard::cli
