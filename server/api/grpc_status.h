#pragma once

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace orchard::api {

// absl and gRPC share the google.rpc code space: the mapping is 1:1.
inline grpc::Status ToGrpcStatus(const absl::Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), std::string(s.message()));
}

}  // namespace orchard::api
