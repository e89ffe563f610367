#pragma once

#include <vector>

#include "nlohmann/json.hpp"
#include "server/api/rest_router.h"

namespace orchard::api {

// The OpenAPI 3.0 document served at /v1/openapi.json, generated from the
// route table so that it cannot drift from what is served: one operation per
// route (operationId, tag = the proto service, path, query and header
// parameters, request body, response and its headers), schemas derived from
// the protobuf descriptors following the JSON mapping the routes use (proto
// field names, 64-bit integers as strings, enums by name, well-known types as
// their JSON forms), the bearer security scheme on everything, plus /healthz,
// /readyz (no security) and /metrics.
nlohmann::json OpenApiDocument(const std::vector<Route>& routes);

}  // namespace orchard::api
