#pragma once

#include <grpcpp/grpcpp.h>
#include <grpcpp/impl/codegen/service_type.h>

#include <memory>
#include <vector>

#include "server/api/metrics.h"
#include "server/api/service_core.h"

namespace orchard::api {

// The gRPC front end: one service object per proto service, each a thin
// adapter that authenticates, calls the ServiceCore and maps the status.
std::vector<std::unique_ptr<grpc::Service>> MakeGrpcServices(ServiceCore* core, Metrics* metrics);

}  // namespace orchard::api
