#include "server/api/rest_router.h"

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "google/protobuf/util/json_util.h"
#include "orchard/v1/job.pb.h"
#include "orchard/v1/orchard.pb.h"
#include "orchard/v1/query.pb.h"
#include "orchard/v1/session.pb.h"
#include "orchard/v1/token.pb.h"
#include "orchard/v1/upload.pb.h"

namespace orchard::api {
namespace {

namespace pb = ::google::protobuf;
namespace v1 = ::orchard::v1;

std::vector<Route> BuildV1Routes() {
  const std::vector<PathBinding> upload_id = {{"id", "resource_name", "uploads/"}};
  std::vector<Route> r;
  auto add = [&r](RouteId id, std::string operation, std::string method, std::string pattern,
                  const pb::Descriptor* request, const pb::Descriptor* response, BodyKind body,
                  std::string summary) -> Route& {
    Route route;
    route.id = id;
    route.operation = std::move(operation);
    route.method = std::move(method);
    route.pattern = std::move(pattern);
    route.request = request;
    route.response = response;
    route.body = body;
    route.summary = std::move(summary);
    r.push_back(std::move(route));
    return r.back();
  };
  const BodyKind none = BodyKind::kNone;
  const BodyKind json = BodyKind::kJson;

  add(RouteId::kListOrchards, "ListOrchards", "GET", "/v1/orchards",
      v1::ListOrchardsRequest::descriptor(), v1::ListOrchardsResponse::descriptor(), none,
      "Lists the orchards the caller may see.");
  add(RouteId::kCreateOrchard, "CreateOrchard", "POST", "/v1/orchards",
      v1::CreateOrchardRequest::descriptor(), v1::CreateOrchardResponse::descriptor(), json,
      "Creates an orchard (allow_existing returns an existing one).");
  add(RouteId::kGetOrchard, "GetOrchard", "GET", "/v1/orchards/{name}",
      v1::GetOrchardRequest::descriptor(), v1::GetOrchardResponse::descriptor(), none,
      "Gets one orchard.");
  add(RouteId::kImportTrees, "ImportTrees", "POST", "/v1/orchards/{orchard}/trees:import",
      v1::ImportTreesRequest::descriptor(), v1::ImportTreesResponse::descriptor(), json,
      "Imports a tree layout (creates the orchard if missing); replace=true makes it the "
      "whole imported layout.");
  add(RouteId::kListTrees, "ListTrees", "GET", "/v1/orchards/{orchard}/trees",
      v1::ListTreesRequest::descriptor(), v1::ListTreesResponse::descriptor(), none,
      "The orchard's trees (imported and detected).");

  {
    Route& route =
        add(RouteId::kCreateUpload, "CreateUpload", "POST", "/v1/uploads",
            v1::CreateUploadRequest::descriptor(), v1::CreateUploadResponse::descriptor(), json,
            "Announces a bag upload (size, SHA-256); resumes an unfinished upload "
            "of the same content. Continue with PATCH at Location.");
    route.success_status = 201;
    route.response_headers = {"Location", "Upload-Offset", "Upload-Length"};
  }
  {
    Route& route = add(RouteId::kGetUploadOffset, "GetUploadOffset", "HEAD", "/v1/uploads/{id}",
                       v1::QueryWriteStatusRequest::descriptor(), nullptr, none,
                       "The committed offset of an upload (tus-style), in headers.");
    route.bindings = upload_id;
    route.response_headers = {"Upload-Offset", "Upload-Length"};
  }
  {
    Route& route =
        add(RouteId::kGetUpload, "GetUpload", "GET", "/v1/uploads/{id}",
            v1::QueryWriteStatusRequest::descriptor(), v1::QueryWriteStatusResponse::descriptor(),
            none, "An upload's state and committed size.");
    route.bindings = upload_id;
    route.response_headers = {"Upload-Offset", "Upload-Length"};
  }
  {
    Route& route = add(RouteId::kWriteUpload, "WriteUpload", "PATCH", "/v1/uploads/{id}",
                       v1::QueryWriteStatusRequest::descriptor(), nullptr, BodyKind::kBytes,
                       "Appends bytes at Upload-Offset, which must equal the committed size "
                       "(409 otherwise); the upload completes (SHA-256 checked) when the last "
                       "byte arrives.");
    route.bindings = upload_id;
    route.success_status = 204;
    route.body_content_type = "application/offset+octet-stream";
    route.request_headers = {"Upload-Offset"};
    route.response_headers = {"Upload-Offset", "Upload-Length"};
  }

  add(RouteId::kCreateSession, "CreateSession", "POST", "/v1/sessions",
      v1::CreateSessionRequest::descriptor(), v1::CreateSessionResponse::descriptor(), json,
      "Creates a session from complete uploads and queues its localization job.");
  add(RouteId::kListSessions, "ListSessions", "GET", "/v1/sessions",
      v1::ListSessionsRequest::descriptor(), v1::ListSessionsResponse::descriptor(), none,
      "Lists sessions, optionally of one orchard.");
  add(RouteId::kGetSession, "GetSession", "GET", "/v1/sessions/{id}",
      v1::GetSessionRequest::descriptor(), v1::GetSessionResponse::descriptor(), none,
      "Gets one session.");
  add(RouteId::kDeleteSession, "DeleteSession", "DELETE", "/v1/sessions/{id}",
      v1::DeleteSessionRequest::descriptor(), v1::DeleteSessionResponse::descriptor(), none,
      "Deletes a session with its fruits (not while its job runs).");

  add(RouteId::kListJobs, "ListJobs", "GET", "/v1/jobs", v1::ListJobsRequest::descriptor(),
      v1::ListJobsResponse::descriptor(), none, "Lists jobs.");
  add(RouteId::kGetJob, "GetJob", "GET", "/v1/jobs/{id}", v1::GetJobRequest::descriptor(),
      v1::GetJobResponse::descriptor(), none, "Gets one job.");
  add(RouteId::kCancelJob, "CancelJob", "POST", "/v1/jobs/{id}:cancel",
      v1::CancelJobRequest::descriptor(), v1::CancelJobResponse::descriptor(), json,
      "Requests cancellation: a queued job at once, a running one at its next stage.");
  {
    Route& route = add(RouteId::kWatchJob, "WatchJob", "GET", "/v1/jobs/{id}:watch",
                       v1::WatchJobRequest::descriptor(), v1::Job::descriptor(), none,
                       "Streams the job (newline-delimited JSON, one Job a line) whenever it "
                       "changes, ending after a terminal state.");
    route.streaming = true;
  }

  add(RouteId::kGetCounts, "GetCounts", "GET", "/v1/orchards/{orchard}/counts",
      v1::GetCountsRequest::descriptor(), v1::GetCountsResponse::descriptor(), none,
      "Fruit counts by session, row or tree.");
  add(RouteId::kListFruits, "ListFruits", "GET", "/v1/orchards/{orchard}/fruits",
      v1::ListFruitsRequest::descriptor(), v1::ListFruitsResponse::descriptor(), none,
      "Lists counted fruits (paginated).");
  add(RouteId::kExport, "Export", "GET", "/v1/orchards/{orchard}/export",
      v1::ExportRequest::descriptor(), v1::ExportResponse::descriptor(), none,
      "The whole orchard: sessions, fruits, identities.");

  add(RouteId::kCreateToken, "CreateToken", "POST", "/v1/tokens",
      v1::CreateTokenRequest::descriptor(), v1::CreateTokenResponse::descriptor(), json,
      "Creates an API token; the secret is returned only here.");
  add(RouteId::kListTokens, "ListTokens", "GET", "/v1/tokens", v1::ListTokensRequest::descriptor(),
      v1::ListTokensResponse::descriptor(), none, "Lists API tokens (metadata only).");
  add(RouteId::kDeleteToken, "DeleteToken", "DELETE", "/v1/tokens/{id}",
      v1::DeleteTokenRequest::descriptor(), v1::DeleteTokenResponse::descriptor(), none,
      "Deletes an API token.");
  return r;
}

// One segment of a pattern: a literal, or prefix{param}suffix.
struct PatternSegment {
  std::string literal;  // whole segment when !has_param, else the prefix
  bool has_param = false;
  std::string param;
  std::string suffix;
};

absl::StatusOr<std::vector<PatternSegment>> ParsePattern(absl::string_view pattern) {
  if (!absl::StartsWith(pattern, "/")) {
    return absl::InvalidArgumentError(absl::StrCat("pattern must start with '/': ", pattern));
  }
  std::vector<PatternSegment> segments;
  for (absl::string_view part : absl::StrSplit(pattern.substr(1), '/')) {
    PatternSegment seg;
    const size_t open = part.find('{');
    if (open == absl::string_view::npos) {
      if (part.find('}') != absl::string_view::npos) {
        return absl::InvalidArgumentError(absl::StrCat("unbalanced '}' in pattern ", pattern));
      }
      seg.literal = std::string(part);
    } else {
      const size_t close = part.find('}', open);
      if (close == absl::string_view::npos) {
        return absl::InvalidArgumentError(absl::StrCat("unbalanced '{' in pattern ", pattern));
      }
      seg.has_param = true;
      seg.literal = std::string(part.substr(0, open));
      seg.param = std::string(part.substr(open + 1, close - open - 1));
      seg.suffix = std::string(part.substr(close + 1));
      if (seg.param.empty()) {
        return absl::InvalidArgumentError(absl::StrCat("empty parameter in pattern ", pattern));
      }
      for (char c : seg.param) {
        if (!absl::ascii_isalnum(static_cast<unsigned char>(c)) && c != '_') {
          return absl::InvalidArgumentError(
              absl::StrCat("bad parameter name '", seg.param, "' in pattern ", pattern));
        }
      }
      if (absl::StrContains(seg.literal, '}') || absl::StrContains(seg.suffix, '{') ||
          absl::StrContains(seg.suffix, '}')) {
        return absl::InvalidArgumentError(
            absl::StrCat("at most one parameter per segment in pattern ", pattern));
      }
    }
    segments.push_back(std::move(seg));
  }
  return segments;
}

std::string ValueDescription(const pb::FieldDescriptor& field) {
  if (field.type() == pb::FieldDescriptor::TYPE_ENUM) return field.enum_type()->full_name();
  if (field.type() == pb::FieldDescriptor::TYPE_MESSAGE) return field.message_type()->full_name();
  return field.type_name();
}

absl::Status BadValue(const pb::FieldDescriptor& field, absl::string_view key,
                      absl::string_view value, absl::string_view why = "") {
  return absl::InvalidArgumentError(
      absl::StrCat("parameter ", key, ": \"", value, "\" is not a valid ", ValueDescription(field),
                   why.empty() ? "" : " (", why, why.empty() ? "" : ")"));
}

// Scalar conversion by C++ type (shared by plain fields and wrapper messages).
absl::StatusOr<nlohmann::json> ScalarToJson(const pb::FieldDescriptor& field,
                                            const pb::FieldDescriptor& reported,
                                            absl::string_view key, absl::string_view value) {
  switch (field.cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_INT32: {
      int32_t v;
      if (!absl::SimpleAtoi(value, &v)) return BadValue(reported, key, value);
      return nlohmann::json(v);
    }
    case pb::FieldDescriptor::CPPTYPE_UINT32: {
      uint32_t v;
      if (!absl::SimpleAtoi(value, &v)) return BadValue(reported, key, value);
      return nlohmann::json(v);
    }
    case pb::FieldDescriptor::CPPTYPE_INT64: {
      int64_t v;
      if (!absl::SimpleAtoi(value, &v)) return BadValue(reported, key, value);
      return nlohmann::json(std::to_string(v));  // 64-bit integers are JSON strings
    }
    case pb::FieldDescriptor::CPPTYPE_UINT64: {
      uint64_t v;
      if (!absl::SimpleAtoi(value, &v)) return BadValue(reported, key, value);
      return nlohmann::json(std::to_string(v));
    }
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
    case pb::FieldDescriptor::CPPTYPE_FLOAT: {
      double v;
      if (!absl::SimpleAtod(value, &v)) return BadValue(reported, key, value);
      if (std::isnan(v)) return nlohmann::json("NaN");
      if (std::isinf(v)) return nlohmann::json(v > 0 ? "Infinity" : "-Infinity");
      if (field.cpp_type() == pb::FieldDescriptor::CPPTYPE_FLOAT && std::fabs(v) > FLT_MAX) {
        return BadValue(reported, key, value, "out of range");
      }
      return nlohmann::json(v);
    }
    case pb::FieldDescriptor::CPPTYPE_BOOL: {
      const std::string lower = absl::AsciiStrToLower(value);
      if (lower == "true" || lower == "1") return nlohmann::json(true);
      if (lower == "false" || lower == "0") return nlohmann::json(false);
      return BadValue(reported, key, value, "true, false, 1 or 0");
    }
    case pb::FieldDescriptor::CPPTYPE_ENUM: {
      const pb::EnumDescriptor* type = field.enum_type();
      if (type->FindValueByName(std::string(value)) != nullptr) {
        return nlohmann::json(std::string(value));
      }
      int number;
      if (absl::SimpleAtoi(value, &number) && type->FindValueByNumber(number) != nullptr) {
        return nlohmann::json(type->FindValueByNumber(number)->name());
      }
      std::vector<std::string> names;
      for (int i = 0; i < type->value_count(); ++i) names.push_back(type->value(i)->name());
      return BadValue(reported, key, value, absl::StrCat("one of ", absl::StrJoin(names, ", ")));
    }
    case pb::FieldDescriptor::CPPTYPE_STRING:
      // Bytes go as base64 text; the JSON parser checks them.
      return nlohmann::json(std::string(value));
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      break;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("parameter ", key, " (", ValueDescription(reported),
                   ") cannot be set from the URL; send it in a JSON body"));
}

bool IsWrapper(const pb::Descriptor& message) {
  return message.file()->name() == "google/protobuf/wrappers.proto";
}

bool IsTextWellKnown(const pb::Descriptor& message) {
  const std::string& name = message.full_name();
  return name == "google.protobuf.Timestamp" || name == "google.protobuf.Duration" ||
         name == "google.protobuf.FieldMask";
}

bool IsBlank(absl::string_view text) {
  for (char c : text) {
    if (!absl::ascii_isspace(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

}  // namespace

const std::vector<Route>& V1Routes() {
  static const auto* routes = new std::vector<Route>(BuildV1Routes());
  return *routes;
}

absl::StatusOr<std::vector<std::string>> PatternParams(absl::string_view pattern) {
  absl::StatusOr<std::vector<PatternSegment>> segments = ParsePattern(pattern);
  if (!segments.ok()) return segments.status();
  std::vector<std::string> params;
  for (const PatternSegment& seg : *segments) {
    if (seg.has_param) params.push_back(seg.param);
  }
  return params;
}

std::optional<PathParams> MatchPath(absl::string_view pattern, absl::string_view path) {
  absl::StatusOr<std::vector<PatternSegment>> segments = ParsePattern(pattern);
  if (!segments.ok() || !absl::StartsWith(path, "/")) return std::nullopt;
  std::vector<absl::string_view> parts = absl::StrSplit(path.substr(1), '/');
  if (parts.size() != segments->size()) return std::nullopt;
  PathParams params;
  for (size_t i = 0; i < parts.size(); ++i) {
    const PatternSegment& seg = (*segments)[i];
    absl::string_view part = parts[i];
    if (!seg.has_param) {
      if (part != seg.literal) return std::nullopt;
      continue;
    }
    if (part.size() <= seg.literal.size() + seg.suffix.size() ||
        !absl::StartsWith(part, seg.literal) || !absl::EndsWith(part, seg.suffix)) {
      return std::nullopt;
    }
    absl::string_view value =
        part.substr(seg.literal.size(), part.size() - seg.literal.size() - seg.suffix.size());
    if (seg.suffix.empty() && absl::StrContains(value, ':')) return std::nullopt;
    params.emplace_back(seg.param, std::string(value));
  }
  return params;
}

RouteLookup FindRoute(const std::vector<Route>& routes, absl::string_view method,
                      absl::string_view path) {
  RouteLookup lookup;
  RouteLookup head_fallback;
  std::set<std::string> allowed;
  for (const Route& route : routes) {
    std::optional<PathParams> params = MatchPath(route.pattern, path);
    if (!params.has_value()) continue;
    if (route.method == method) {
      lookup.route = &route;
      lookup.params = std::move(*params);
      return lookup;
    }
    if (method == "HEAD" && route.method == "GET" && head_fallback.route == nullptr) {
      head_fallback.route = &route;
      head_fallback.params = std::move(*params);
    }
    allowed.insert(route.method);
    if (route.method == "GET") allowed.insert("HEAD");
  }
  if (head_fallback.route != nullptr) return head_fallback;
  lookup.allowed.assign(allowed.begin(), allowed.end());
  return lookup;
}

const pb::FieldDescriptor* FindQueryField(const pb::Descriptor& message, absl::string_view key) {
  const std::string name(key);
  const pb::FieldDescriptor* field = message.FindFieldByName(name);
  for (int i = 0; field == nullptr && i < message.field_count(); ++i) {
    if (message.field(i)->json_name() == name) field = message.field(i);
  }
  return field;
}

absl::StatusOr<nlohmann::json> QueryValueToJson(const pb::FieldDescriptor& field,
                                                absl::string_view key, absl::string_view value) {
  if (field.is_map()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "parameter ", key, " is a map and cannot be set from the URL; send it in a JSON body"));
  }
  if (field.cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
    const pb::Descriptor& type = *field.message_type();
    if (IsTextWellKnown(type)) return nlohmann::json(std::string(value));
    if (IsWrapper(type)) {
      const pb::FieldDescriptor* inner = type.FindFieldByName("value");
      if (inner != nullptr) return ScalarToJson(*inner, field, key, value);
    }
  }
  return ScalarToJson(field, field, key, value);
}

absl::Status JsonToMessage(absl::string_view json, pb::Message* message) {
  pb::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const pb::util::Status status =
      pb::util::JsonStringToMessage(pb::StringPiece(json.data(), json.size()), message, options);
  if (status.ok()) return absl::OkStatus();
  return absl::InvalidArgumentError(std::string(status.message()));
}

absl::StatusOr<int64_t> ParseLengthHeader(absl::string_view name, absl::string_view value) {
  value = absl::StripAsciiWhitespace(value);
  if (value.empty())
    return absl::InvalidArgumentError(absl::StrCat("the ", name, " header is required"));
  int64_t n;
  if (value.find_first_not_of("0123456789") != absl::string_view::npos ||
      !absl::SimpleAtoi(value, &n)) {
    return absl::InvalidArgumentError(
        absl::StrCat("the ", name, " header must be a non-negative integer, not \"", value, "\""));
  }
  return n;
}

absl::StatusOr<std::string> MessageToJson(const pb::Message& message) {
  pb::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string out;
  const pb::util::Status status = pb::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) {
    return absl::InternalError(absl::StrCat("printing ", message.GetDescriptor()->full_name(),
                                            " as JSON: ", std::string(status.message())));
  }
  return out;
}

absl::StatusOr<std::unique_ptr<pb::Message>> BuildRequest(const Route& route,
                                                          const PathParams& path,
                                                          const QueryParams& query,
                                                          absl::string_view json_body) {
  if (route.request == nullptr) return absl::InternalError("route has no request type");
  const pb::Message* prototype =
      pb::MessageFactory::generated_factory()->GetPrototype(route.request);
  if (prototype == nullptr) {
    return absl::InternalError(
        absl::StrCat("no generated message for ", route.request->full_name()));
  }
  std::unique_ptr<pb::Message> message(prototype->New());
  if (route.body == BodyKind::kJson && !IsBlank(json_body)) {
    absl::Status parsed = JsonToMessage(json_body, message.get());
    if (!parsed.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("request body: ", parsed.message()));
    }
  }

  // Query and path parameters as one JSON object of the request message.
  nlohmann::json overlay = nlohmann::json::object();
  std::set<std::string> from_query;
  for (const auto& [key, value] : query) {
    const pb::FieldDescriptor* field = FindQueryField(*route.request, key);
    if (field == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("unknown query parameter \"", key, "\" for ", route.request->full_name()));
    }
    absl::StatusOr<nlohmann::json> converted = QueryValueToJson(*field, key, value);
    if (!converted.ok()) return converted.status();
    const std::string& name = field->name();
    if (field->is_repeated()) {
      if (!overlay.contains(name)) overlay[name] = nlohmann::json::array();
      overlay[name].push_back(*std::move(converted));
    } else {
      if (!from_query.insert(name).second) {
        return absl::InvalidArgumentError(
            absl::StrCat("query parameter ", key, " is given more than once"));
      }
      overlay[name] = *std::move(converted);
    }
  }
  for (const auto& [param, value] : path) {
    std::string field_name = param;
    std::string prefix;
    for (const PathBinding& binding : route.bindings) {
      if (binding.param == param) {
        field_name = binding.field;
        prefix = binding.prefix;
      }
    }
    const pb::FieldDescriptor* field = route.request->FindFieldByName(field_name);
    if (field == nullptr || field->is_repeated()) {
      return absl::InternalError(absl::StrCat("route ", route.Label(), ": path parameter ", param,
                                              " names no field of ", route.request->full_name()));
    }
    absl::StatusOr<nlohmann::json> converted =
        QueryValueToJson(*field, param, absl::StrCat(prefix, value));
    if (!converted.ok()) return converted.status();
    overlay[field->name()] = *std::move(converted);
  }
  if (overlay.empty()) return message;

  std::string overlay_text;
  try {
    overlay_text = overlay.dump();
  } catch (const nlohmann::json::exception&) {
    return absl::InvalidArgumentError("query or path parameters are not valid UTF-8");
  }
  std::unique_ptr<pb::Message> from_url(prototype->New());
  absl::Status parsed = JsonToMessage(overlay_text, from_url.get());
  if (!parsed.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("URL parameters: ", parsed.message()));
  }
  const pb::Reflection* reflection = message->GetReflection();
  for (const auto& item : overlay.items()) {
    reflection->ClearField(message.get(), route.request->FindFieldByName(item.key()));
  }
  message->MergeFrom(*from_url);
  return message;
}

}  // namespace orchard::api
