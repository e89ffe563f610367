#pragma once

// The REST route table of API v1 and the pure parts of serving it: matching a
// path against the route patterns and mapping path parameters, query
// parameters and a JSON body onto a route's request message (protobuf's JSON
// mapping). Nothing here calls the service core or touches a socket: the
// handlers that bind each route to the core are in rest_handlers.h, the HTTP
// server in rest_server.h, and the OpenAPI document is generated from the same
// table (openapi.h).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "nlohmann/json.hpp"

namespace google::protobuf {
class Descriptor;
class FieldDescriptor;
class Message;
}  // namespace google::protobuf

namespace orchard::api {

// What a route reads from the request body.
enum class BodyKind {
  kNone,   // no body (a body sent anyway is ignored): the request is path + query
  kJson,   // a JSON object of the request message, merged with path + query
  kBytes,  // raw bytes, read by the handler (tus-style upload PATCH)
};

// The handler of a route (rest_handlers.cc has one switch case per id, so a
// route without a handler does not compile).
enum class RouteId {
  kListOrchards,
  kCreateOrchard,
  kGetOrchard,
  kImportTrees,
  kListTrees,
  kCreateUpload,
  kGetUploadOffset,
  kGetUpload,
  kWriteUpload,
  kCreateSession,
  kListSessions,
  kGetSession,
  kDeleteSession,
  kListJobs,
  kGetJob,
  kCancelJob,
  kWatchJob,
  kGetCounts,
  kListFruits,
  kExport,
  kCreateToken,
  kListTokens,
  kDeleteToken,
};

// A path parameter that sets a request field of another name, with a prefix
// ("{id}" -> resource_name = "uploads/" + id). Parameters without a binding set
// the field of their own name.
struct PathBinding {
  std::string param;
  std::string field;
  std::string prefix;
};

struct Route {
  RouteId id;
  std::string operation;  // OpenAPI operationId, the core method's name mostly
  std::string method;     // "GET", "POST", "PATCH", "DELETE", "HEAD"
  // Literal segments and "{param}" segments, a parameter optionally followed
  // by a literal suffix: "/v1/orchards/{name}", "/v1/jobs/{id}:cancel".
  std::string pattern;
  const google::protobuf::Descriptor* request = nullptr;
  // The JSON response body's message; null: no body (204, HEAD).
  const google::protobuf::Descriptor* response = nullptr;
  BodyKind body = BodyKind::kNone;
  int success_status = 200;
  // The response is a stream of `response` messages, one JSON document a line.
  bool streaming = false;
  std::string summary;
  std::vector<PathBinding> bindings;
  // kBytes: the required Content-Type.
  std::string body_content_type;
  // Headers the route reads / sets (documented in OpenAPI; all integers but Location).
  std::vector<std::string> request_headers;
  std::vector<std::string> response_headers;

  // "GET /v1/orchards/{name}": the metrics and log label.
  std::string Label() const { return method + " " + pattern; }
};

// The v1 route table (built once; references stay valid).
const std::vector<Route>& V1Routes();

// Path parameters in pattern order: {name, value}.
using PathParams = std::vector<std::pair<std::string, std::string>>;

// Matches an (already percent-decoded) path against a pattern. A parameter
// matches one non-empty segment part; a parameter with no literal suffix does
// not match a value containing ':' (so "/v1/jobs/{id}" leaves
// "/v1/jobs/7:watch" to "/v1/jobs/{id}:watch").
std::optional<PathParams> MatchPath(absl::string_view pattern, absl::string_view path);

// The parameter names of a pattern, in order; INVALID_ARGUMENT for a malformed
// pattern (unbalanced braces, two parameters in a segment, empty name).
absl::StatusOr<std::vector<std::string>> PatternParams(absl::string_view pattern);

struct RouteLookup {
  const Route* route = nullptr;
  PathParams params;
  // When `route` is null: the methods the path does have (empty: 404, else 405).
  std::vector<std::string> allowed;
};

// The route for `method` and `path`. HEAD also matches GET routes.
RouteLookup FindRoute(const std::vector<Route>& routes, absl::string_view method,
                      absl::string_view path);

// Query parameters as cpp-httplib gives them (a key may repeat).
using QueryParams = std::multimap<std::string, std::string>;

// The top-level field of `message` a query key names (its proto name or JSON
// name); null when there is none.
const google::protobuf::FieldDescriptor* FindQueryField(const google::protobuf::Descriptor& message,
                                                        absl::string_view key);

// Converts one query parameter value by its field's type to the JSON value the
// protobuf JSON mapping expects: integers (range-checked; 64-bit ones as JSON
// strings), floating point, bools (true/false/1/0), enums by value name (or
// number), strings, bytes (base64 text) and Timestamp/Duration/FieldMask
// (text). INVALID_ARGUMENT naming the parameter otherwise.
absl::StatusOr<nlohmann::json> QueryValueToJson(const google::protobuf::FieldDescriptor& field,
                                                absl::string_view key, absl::string_view value);

// Builds the route's request message: the JSON body (BodyKind::kJson; empty
// means {}), then the query parameters, then the path parameters, each later
// source replacing a field an earlier one set. Unknown fields anywhere are
// INVALID_ARGUMENT naming the field.
absl::StatusOr<std::unique_ptr<google::protobuf::Message>> BuildRequest(
    const Route& route, const PathParams& path, const QueryParams& query,
    absl::string_view json_body);

// Parses `json` into `message` (unknown fields rejected); INVALID_ARGUMENT
// with protobuf's message otherwise.
absl::Status JsonToMessage(absl::string_view json, google::protobuf::Message* message);

// Upload-Offset, Upload-Length, Content-Length: a non-negative decimal
// integer; INVALID_ARGUMENT naming the header otherwise (also when empty).
absl::StatusOr<int64_t> ParseLengthHeader(absl::string_view name, absl::string_view value);

// Prints `message` with the REST options: proto field names, primitive fields
// always printed, enums by name.
absl::StatusOr<std::string> MessageToJson(const google::protobuf::Message& message);

}  // namespace orchard::api
