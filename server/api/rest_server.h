#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/api/principal.h"

namespace httplib {
class Request;
class Response;
class ContentReader;
class Server;
}  // namespace httplib

namespace orchard::api {

class Metrics;
class ServiceCore;

struct RestOptions {
  // The dashboard's files (index.html, app.js, style.css): served at "/" and
  // "/web/...". Empty or missing: no dashboard.
  std::string web_root;
  // Largest JSON request body (413 above). Upload PATCH bodies are streamed
  // into the core chunk by chunk and have no limit here.
  int64_t max_body_bytes = int64_t{8} << 20;
  // TLS when both are set: PEM certificate (chain) and private key paths.
  std::string tls_cert;
  std::string tls_key;
  // Worker threads (each open watch stream holds one).
  int threads = 32;
  // Largest WriteChunk an upload PATCH body is split into.
  int64_t upload_chunk_bytes = int64_t{1} << 20;
};

// The REST/JSON front end on cpp-httplib: the v1 routes (rest_router.h) over
// the service core, /v1/openapi.json, /healthz, /readyz, /metrics and the
// dashboard's static files. Every route but /healthz, /readyz and the static
// files needs "Authorization: Bearer TOKEN". Each request is logged (spdlog:
// method, path, status, ms) and counted in Metrics as frontend "rest".
class RestServer {
 public:
  // `core` must outlive the server; `metrics` may be null (no /metrics).
  RestServer(ServiceCore* core, Metrics* metrics, RestOptions options);
  ~RestServer();
  RestServer(const RestServer&) = delete;
  RestServer& operator=(const RestServer&) = delete;

  // Binds the listening socket; port 0 picks a free one. Returns the bound
  // port. FAILED_PRECONDITION when the TLS files cannot be loaded or Bind ran
  // before, UNAVAILABLE when the address cannot be bound.
  absl::StatusOr<int> Bind(const std::string& host, int port);

  // Serves until Stop() (call Bind first; returns at once otherwise).
  void Serve();

  // Stops accepting, ends watch streams (within about a second) and makes
  // Serve() return. Safe from any thread, more than once, and before Serve.
  void Stop();

  int port() const { return port_; }
  bool tls() const { return tls_; }

 private:
  void Install();
  void HandleApi(const httplib::Request& req, httplib::Response& res,
                 const httplib::ContentReader* body_reader);
  void HandleIndex(const httplib::Request& req, httplib::Response& res);
  // The caller of a request from its "Authorization: Bearer" header.
  absl::StatusOr<Principal> Authenticate(const httplib::Request& req) const;

  ServiceCore* core_;
  Metrics* metrics_;
  RestOptions options_;
  std::unique_ptr<httplib::Server> server_;
  std::string openapi_json_;
  absl::Status config_status_;
  bool tls_ = false;
  bool bound_ = false;
  int port_ = 0;
  std::atomic<bool> serving_{false};
  std::atomic<bool> stopping_{false};
};

}  // namespace orchard::api
