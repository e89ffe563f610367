#pragma once

// The binding of each REST route (rest_router.h) to the service core: one call
// per route, plus the HTTP-only parts (upload headers, the PATCH body split
// into chunks, the job watch stream). Transport-free: the HTTP server hands in
// header lookup and a body reader and writes the reply out.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "server/api/principal.h"
#include "server/api/rest_router.h"

namespace google::protobuf {
class Message;
}

namespace orchard::api {

class Metrics;
class ServiceCore;

// Receives one piece of a request body; returns false to stop reading.
using BodyReceiver = std::function<bool(const char* data, size_t size)>;
// Writes one line of a streamed response (the newline is added); false when
// the client is gone.
using LineWriter = std::function<bool(std::string_view line)>;

struct RestCall {
  ServiceCore* core = nullptr;
  const Principal* principal = nullptr;
  const Route* route = nullptr;
  const google::protobuf::Message* request = nullptr;
  // A request header (case-insensitive name); empty when absent.
  std::function<std::string(const std::string& name)> header;
  // BodyKind::kBytes routes: streams the body into the receiver; false when the
  // body could not be read whole (client gone, or the receiver stopped).
  std::function<bool(const BodyReceiver& receiver)> read_body;
  // Set when the server stops: streams end.
  const std::atomic<bool>* stopping = nullptr;
  Metrics* metrics = nullptr;  // may be null
  // Largest WriteChunk a PATCH body is split into.
  int64_t chunk_bytes = int64_t{1} << 20;
};

struct RestReply {
  int http_status = 200;
  std::vector<std::pair<std::string, std::string>> headers;
  // Printed as the JSON body; null: no body.
  std::unique_ptr<google::protobuf::Message> body;
  // A streamed reply (set instead of `body`): runs on the serving thread after
  // the headers went out and writes JSON lines until done, the client is gone
  // or the server stops. Owns everything it needs.
  std::function<void(const LineWriter& write)> stream;
};

// Runs the route's handler. Statuses are the core's (or INVALID_ARGUMENT /
// ABORTED for bad upload headers); the server maps them to HTTP.
absl::StatusOr<RestReply> HandleRoute(const RestCall& call);

}  // namespace orchard::api
