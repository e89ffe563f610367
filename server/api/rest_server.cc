#include "server/api/rest_server.h"

#include <httplib.h>

#include <chrono>
#include <exception>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "google/protobuf/message.h"
#include "server/api/http_status.h"
#include "server/api/metrics.h"
#include "server/api/openapi.h"
#include "server/api/rest_handlers.h"
#include "server/api/rest_router.h"
#include "server/api/service_core.h"
#include "spdlog/spdlog.h"

namespace orchard::api {
namespace {

using Clock = std::chrono::steady_clock;

constexpr char kJson[] = "application/json";
constexpr char kNdjson[] = "application/x-ndjson";
// The most of a refused request's body read and dropped to keep the connection.
constexpr int64_t kMaxDrainBytes = int64_t{64} << 20;
constexpr char kDashboardCsp[] =
    "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; "
    "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'";

// What the serving thread knows about its current request: cpp-httplib runs a
// request on one thread from the pre-routing handler to the logger.
struct RequestScratch {
  Clock::time_point start;
  bool started = false;
  std::string label;
};
thread_local RequestScratch scratch;

void WriteError(httplib::Response& res, const absl::Status& status) {
  const int http_status = HttpStatusOf(status);
  res.status = http_status;
  if (http_status == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"orchard\"");
  res.set_content(ErrorBody(status), kJson);
}

// For errors cpp-httplib answers itself (400 bad request line, 404 for a
// method no handler takes, 413, ...).
absl::StatusCode CodeForHttpError(int http_status) {
  switch (http_status) {
    case 400:
      return absl::StatusCode::kInvalidArgument;
    case 401:
      return absl::StatusCode::kUnauthenticated;
    case 403:
      return absl::StatusCode::kPermissionDenied;
    case 404:
      return absl::StatusCode::kNotFound;
    case 413:
    case 429:
      return absl::StatusCode::kResourceExhausted;
    case 501:
      return absl::StatusCode::kUnimplemented;
    case 503:
      return absl::StatusCode::kUnavailable;
    default:
      return http_status < 500 ? absl::StatusCode::kFailedPrecondition
                               : absl::StatusCode::kInternal;
  }
}

bool IsQuietPath(const std::string& path) {
  return path == "/healthz" || path == "/readyz" || path == "/metrics";
}

// The body of a JSON route, at most `limit` bytes.
absl::StatusOr<std::string> ReadJsonBody(const httplib::Request& req,
                                         const httplib::ContentReader* reader, int64_t limit) {
  const absl::Status too_big = WithHttpStatus(
      absl::ResourceExhaustedError(absl::StrCat("request body over ", limit, " bytes")), 413);
  if (reader == nullptr) {
    if (static_cast<int64_t>(req.body.size()) > limit) return too_big;
    return req.body;
  }
  std::string body;
  bool over = false;
  const bool read = (*reader)([&](const char* data, size_t n) {
    if (static_cast<int64_t>(body.size() + n) > limit) {
      over = true;
      return false;
    }
    body.append(data, n);
    return true;
  });
  if (over) return too_big;
  if (!read) return absl::InvalidArgumentError("the request body could not be read");
  return body;
}

void WriteReply(httplib::Response& res, RestReply reply) {
  res.status = reply.http_status;
  for (const auto& [name, value] : reply.headers) res.set_header(name, value);
  if (reply.stream) {
    auto stream = std::make_shared<std::function<void(const LineWriter&)>>(std::move(reply.stream));
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(kNdjson, [stream](size_t, httplib::DataSink& sink) {
      const LineWriter write = [&sink](std::string_view line) {
        std::string text(line);
        text.push_back('\n');
        return sink.write(text.data(), text.size());
      };
      (*stream)(write);
      sink.done();
      return true;
    });
    return;
  }
  if (reply.body != nullptr) {
    absl::StatusOr<std::string> json = MessageToJson(*reply.body);
    if (!json.ok()) {
      WriteError(res, json.status());
      return;
    }
    res.set_content(*json, kJson);
  }
}

bool RequestHasBody(const httplib::Request& req) {
  if (absl::StrContains(absl::AsciiStrToLower(req.get_header_value("Transfer-Encoding")),
                        "chunked")) {
    return true;
  }
  int64_t length = 0;
  return absl::SimpleAtoi(req.get_header_value("Content-Length"), &length) && length > 0;
}

std::optional<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace

RestServer::RestServer(ServiceCore* core, Metrics* metrics, RestOptions options)
    : core_(core), metrics_(metrics), options_(std::move(options)) {
  const bool has_cert = !options_.tls_cert.empty();
  const bool has_key = !options_.tls_key.empty();
  if (has_cert != has_key) {
    config_status_ = absl::FailedPreconditionError("TLS needs both a certificate and a key path");
  }
  if (has_cert && has_key) {
    server_ =
        std::make_unique<httplib::SSLServer>(options_.tls_cert.c_str(), options_.tls_key.c_str());
    tls_ = true;
  } else {
    server_ = std::make_unique<httplib::Server>();
  }
  openapi_json_ =
      OpenApiDocument(V1Routes()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  Install();
}

RestServer::~RestServer() { Stop(); }

void RestServer::Install() {
  const size_t threads = static_cast<size_t>(std::max(options_.threads, 2));
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  // PATCH bodies are streamed without a limit; every other body is held to
  // max_body_bytes (pre-routing below, and while a JSON body is read).
  server_->set_payload_max_length(std::numeric_limits<size_t>::max());
  server_->set_default_headers(
      {{"X-Content-Type-Options", "nosniff"}, {"Referrer-Policy", "no-referrer"}});

  server_->set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    scratch.start = Clock::now();
    scratch.started = true;
    scratch.label.clear();
    if (req.method != "PATCH") {
      int64_t length = 0;
      const std::string header = req.get_header_value("Content-Length");
      const bool chunked = absl::StrContains(
          absl::AsciiStrToLower(req.get_header_value("Transfer-Encoding")), "chunked");
      const bool bodyless = req.method == "GET" || req.method == "HEAD" || req.method == "OPTIONS";
      if ((!header.empty() && absl::SimpleAtoi(header, &length) &&
           length > options_.max_body_bytes) ||
          (chunked && bodyless)) {
        WriteError(res,
                   WithHttpStatus(absl::ResourceExhaustedError(absl::StrCat(
                                      "request body over ", options_.max_body_bytes, " bytes")),
                                  413));
        res.set_header("Connection", "close");
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  server_->set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    const double seconds =
        scratch.started ? std::chrono::duration<double>(Clock::now() - scratch.start).count() : 0;
    std::string label = scratch.label;
    if (label.empty()) {
      label = absl::StartsWith(req.path, "/web/") ? absl::StrCat(req.method, " /web/*")
                                                  : std::string("unmatched");
    }
    if (IsQuietPath(req.path)) {
      spdlog::debug("http {} {} {} {:.1f}ms", req.method, req.path, res.status, seconds * 1e3);
    } else {
      spdlog::info("http {} {} {} {:.1f}ms", req.method, req.path, res.status, seconds * 1e3);
    }
    if (metrics_ != nullptr) metrics_->ObserveRequest("rest", label, res.status, seconds);
    scratch.started = false;
  });

  server_->set_exception_handler(
      [](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown exception";
        try {
          if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        spdlog::error("http {} {}: {}", req.method, req.path, what);
        WriteError(res, absl::InternalError(absl::StrCat("internal error: ", what)));
      });

  server_->set_error_handler(
      httplib::Server::HandlerWithResponse([](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        std::string message = absl::StrCat("HTTP error ", res.status);
        if (res.status == 400) message = "bad request";
        if (res.status == 404) message = absl::StrCat("no route for ", req.method, " ", req.path);
        if (res.status == 413) message = "request body too large";
        WriteError(res,
                   WithHttpStatus(absl::Status(CodeForHttpError(res.status), message), res.status));
        return httplib::Server::HandlerResponse::Handled;
      }));

  // Unauthenticated probes.
  server_->Get("/healthz", [](const httplib::Request& req, httplib::Response& res) {
    scratch.label = absl::StrCat(req.method, " /healthz");
    res.set_content(R"({"status":"ok"})", kJson);
  });
  server_->Get("/readyz", [this](const httplib::Request& req, httplib::Response& res) {
    scratch.label = absl::StrCat(req.method, " /readyz");
    if (core_ != nullptr && core_->Ready()) {
      res.set_content(R"({"status":"ok"})", kJson);
    } else {
      res.status = 503;
      res.set_content(R"({"status":"unavailable"})", kJson);
    }
  });

  // Token-protected documents.
  server_->Get("/metrics", [this](const httplib::Request& req, httplib::Response& res) {
    scratch.label = absl::StrCat(req.method, " /metrics");
    absl::StatusOr<Principal> principal = Authenticate(req);
    if (!principal.ok()) return WriteError(res, principal.status());
    if (metrics_ == nullptr) return WriteError(res, absl::NotFoundError("no metrics"));
    res.set_header("Cache-Control", "no-store");
    res.set_content(metrics_->Serialize(), "text/plain; version=0.0.4; charset=utf-8");
  });
  server_->Get("/v1/openapi.json", [this](const httplib::Request& req, httplib::Response& res) {
    scratch.label = absl::StrCat(req.method, " /v1/openapi.json");
    absl::StatusOr<Principal> principal = Authenticate(req);
    if (!principal.ok()) return WriteError(res, principal.status());
    res.set_content(openapi_json_, kJson);
  });

  // The dashboard.
  server_->Get(
      "/", [this](const httplib::Request& req, httplib::Response& res) { HandleIndex(req, res); });
  server_->Get("/index.html", [this](const httplib::Request& req, httplib::Response& res) {
    HandleIndex(req, res);
  });
  if (!options_.web_root.empty() &&
      !server_->set_mount_point(
          "/web", options_.web_root,
          {{"Cache-Control", "no-cache"}, {"Content-Security-Policy", kDashboardCsp}})) {
    spdlog::warn("dashboard files not found at {}", options_.web_root);
  }

  // The v1 routes.
  const auto api = [this](const httplib::Request& req, httplib::Response& res) {
    HandleApi(req, res, nullptr);
  };
  const auto api_reader = [this](const httplib::Request& req, httplib::Response& res,
                                 const httplib::ContentReader& reader) {
    HandleApi(req, res, &reader);
  };
  const std::string v1 = "/v1/.*";
  server_->Get(v1, api);  // and HEAD
  server_->Post(v1, api);
  server_->Post(v1, api_reader);
  server_->Patch(v1, api);
  server_->Patch(v1, api_reader);
  server_->Delete(v1, api);
  server_->Delete(v1, api_reader);
  server_->Put(v1, api);
  server_->Put(v1, api_reader);
  server_->Options(v1, api);
}

absl::StatusOr<Principal> RestServer::Authenticate(const httplib::Request& req) const {
  const std::string header = req.get_header_value("Authorization");
  if (header.empty()) {
    return absl::UnauthenticatedError("missing credentials: send Authorization: Bearer TOKEN");
  }
  absl::string_view value = absl::StripAsciiWhitespace(header);
  constexpr absl::string_view kScheme = "bearer ";
  if (value.size() <= kScheme.size() ||
      !absl::EqualsIgnoreCase(value.substr(0, kScheme.size()), kScheme)) {
    return absl::UnauthenticatedError("the Authorization header must be: Bearer TOKEN");
  }
  const absl::string_view token = absl::StripAsciiWhitespace(value.substr(kScheme.size()));
  if (token.empty()) return absl::UnauthenticatedError("empty bearer token");
  if (core_ == nullptr) return absl::UnavailableError("no service core");
  return core_->Authenticate(token);
}

void RestServer::HandleIndex(const httplib::Request& req, httplib::Response& res) {
  scratch.label = absl::StrCat(req.method, " /");
  std::optional<std::string> page;
  if (!options_.web_root.empty()) page = ReadFile(options_.web_root + "/index.html");
  if (!page.has_value()) {
    return WriteError(res, absl::NotFoundError("the dashboard is not installed on this server"));
  }
  res.set_header("Cache-Control", "no-cache");
  res.set_header("Content-Security-Policy", kDashboardCsp);
  res.set_content(*page, "text/html; charset=utf-8");
}

void RestServer::HandleApi(const httplib::Request& req, httplib::Response& res,
                           const httplib::ContentReader* body_reader) {
  // cpp-httplib hands POST/PUT/PATCH/DELETE a reader even without a body.
  const httplib::ContentReader* reader = RequestHasBody(req) ? body_reader : nullptr;
  // A body left unread would be parsed as the next request: drain it (up to
  // kMaxDrainBytes) or close the connection after the response. Clients send
  // the body even after an early final answer to "Expect: 100-continue"
  // (curl does), so errors are answered here, after the body, and not there.
  bool body_consumed = reader == nullptr;
  bool reader_used = false;
  const auto close_if_unread = [&] {
    if (body_consumed) return;
    if (!reader_used) {
      int64_t drained = 0;
      const int status = res.status;  // a failed read sets its own
      const bool read = (*reader)([&](const char*, size_t n) {
        drained += static_cast<int64_t>(n);
        return drained <= kMaxDrainBytes;
      });
      res.status = status;
      if (read) return;
    }
    res.set_header("Connection", "close");
  };
  const auto fail = [&](const absl::Status& status) {
    WriteError(res, status);
    close_if_unread();
  };

  const RouteLookup lookup = FindRoute(V1Routes(), req.method, req.path);
  if (lookup.route == nullptr) {
    scratch.label = "unmatched";
    if (lookup.allowed.empty()) {
      return fail(absl::NotFoundError(absl::StrCat("no route for ", req.method, " ", req.path)));
    }
    res.set_header("Allow", absl::StrJoin(lookup.allowed, ", "));
    if (req.method == "OPTIONS") {
      res.status = 204;
      close_if_unread();
      return;
    }
    return fail(WithHttpStatus(
        absl::UnimplementedError(absl::StrCat(req.method, " is not allowed on ", req.path,
                                              "; allowed: ", absl::StrJoin(lookup.allowed, ", "))),
        405));
  }
  const Route& route = *lookup.route;
  scratch.label = absl::StrCat(req.method, " ", route.pattern);

  absl::StatusOr<Principal> principal = Authenticate(req);
  if (!principal.ok()) return fail(principal.status());

  std::string body;
  if (route.body == BodyKind::kJson) {
    reader_used = reader != nullptr;
    absl::StatusOr<std::string> read = ReadJsonBody(req, reader, options_.max_body_bytes);
    body_consumed = read.ok();
    if (!read.ok()) return fail(read.status());
    body = *std::move(read);
  }
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> request =
      BuildRequest(route, lookup.params, req.params, body);
  if (!request.ok()) return fail(request.status());

  RestCall call;
  call.core = core_;
  call.principal = &*principal;
  call.route = &route;
  call.request = request->get();
  call.header = [&req](const std::string& name) { return req.get_header_value(name); };
  call.read_body = [&](const BodyReceiver& receive) {
    if (reader == nullptr) {
      body_consumed = true;
      return req.body.empty() || receive(req.body.data(), req.body.size());
    }
    reader_used = true;
    bool stopped = false;
    const bool read = (*reader)([&](const char* data, size_t n) {
      if (receive(data, n)) return true;
      stopped = true;
      return false;
    });
    body_consumed = read && !stopped;
    return body_consumed;
  };
  call.stopping = &stopping_;
  call.metrics = metrics_;
  call.chunk_bytes = options_.upload_chunk_bytes;

  absl::StatusOr<RestReply> reply = HandleRoute(call);
  if (!reply.ok()) return fail(reply.status());
  WriteReply(res, *std::move(reply));
  close_if_unread();
}

absl::StatusOr<int> RestServer::Bind(const std::string& host, int port) {
  if (!config_status_.ok()) return config_status_;
  if (bound_) return absl::FailedPreconditionError("the REST server is bound already");
  if (!server_->is_valid()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "cannot load the TLS certificate ", options_.tls_cert, " or key ", options_.tls_key));
  }
  if (port < 0 || port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("bad port ", port));
  }
  if (port == 0) {
    const int picked = server_->bind_to_any_port(host);
    if (picked <= 0) return absl::UnavailableError(absl::StrCat("cannot bind ", host, ":0"));
    port = picked;
  } else if (!server_->bind_to_port(host, port)) {
    return absl::UnavailableError(absl::StrCat("cannot bind ", host, ":", port));
  }
  bound_ = true;
  port_ = port;
  return port_;
}

void RestServer::Serve() {
  if (!bound_) {
    spdlog::error("RestServer::Serve called before a successful Bind");
    return;
  }
  serving_ = true;
  if (!stopping_) server_->listen_after_bind();
  serving_ = false;
}

void RestServer::Stop() {
  stopping_ = true;
  // Serve() may be on its way into the listen loop.
  for (int i = 0; i < 400 && serving_ && !server_->is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  server_->stop();
}

}  // namespace orchard::api
