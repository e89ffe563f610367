#include "server/api/openapi.h"

#include <optional>
#include <set>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "google/protobuf/descriptor.h"

namespace orchard::api {
namespace {

namespace pb = ::google::protobuf;
using nlohmann::json;

constexpr char kSchemas[] = "#/components/schemas/";

json Ref(const std::string& name) { return {{"$ref", absl::StrCat(kSchemas, name)}}; }

// Schemas of messages and enums, collected into components/schemas as they
// are referenced.
class SchemaBuilder {
 public:
  json Message(const pb::Descriptor& message) {
    if (std::optional<json> well_known = WellKnown(message)) return *well_known;
    const std::string& name = message.full_name();
    if (building_.insert(name).second) {
      json properties = json::object();
      for (int i = 0; i < message.field_count(); ++i) {
        const pb::FieldDescriptor& field = *message.field(i);
        properties[field.name()] = Field(field);
      }
      schemas_[name] = {{"type", "object"}, {"properties", properties}};
    }
    return Ref(name);
  }

  json Enum(const pb::EnumDescriptor& type) {
    const std::string& name = type.full_name();
    if (building_.insert(name).second) {
      json values = json::array();
      for (int i = 0; i < type.value_count(); ++i) values.push_back(type.value(i)->name());
      schemas_[name] = {{"type", "string"}, {"enum", values}};
    }
    return Ref(name);
  }

  // One field, repeated and map fields included.
  json Field(const pb::FieldDescriptor& field) {
    if (field.is_map()) {
      return {{"type", "object"},
              {"additionalProperties", Value(*field.message_type()->map_value())}};
    }
    if (field.is_repeated()) return {{"type", "array"}, {"items", Value(field)}};
    return Value(field);
  }

  // One value of a field (an element of a repeated field).
  json Value(const pb::FieldDescriptor& field) {
    switch (field.type()) {
      case pb::FieldDescriptor::TYPE_INT32:
      case pb::FieldDescriptor::TYPE_SINT32:
      case pb::FieldDescriptor::TYPE_SFIXED32:
        return {{"type", "integer"}, {"format", "int32"}};
      case pb::FieldDescriptor::TYPE_UINT32:
      case pb::FieldDescriptor::TYPE_FIXED32:
        return {{"type", "integer"}, {"format", "int64"}, {"minimum", 0}};
      case pb::FieldDescriptor::TYPE_INT64:
      case pb::FieldDescriptor::TYPE_SINT64:
      case pb::FieldDescriptor::TYPE_SFIXED64:
        return {{"type", "string"}, {"format", "int64"}};
      case pb::FieldDescriptor::TYPE_UINT64:
      case pb::FieldDescriptor::TYPE_FIXED64:
        return {{"type", "string"}, {"format", "uint64"}};
      case pb::FieldDescriptor::TYPE_DOUBLE:
        return {{"type", "number"}, {"format", "double"}};
      case pb::FieldDescriptor::TYPE_FLOAT:
        return {{"type", "number"}, {"format", "float"}};
      case pb::FieldDescriptor::TYPE_BOOL:
        return {{"type", "boolean"}};
      case pb::FieldDescriptor::TYPE_STRING:
        return {{"type", "string"}};
      case pb::FieldDescriptor::TYPE_BYTES:
        return {{"type", "string"}, {"format", "byte"}};
      case pb::FieldDescriptor::TYPE_ENUM:
        return Enum(*field.enum_type());
      case pb::FieldDescriptor::TYPE_MESSAGE:
      case pb::FieldDescriptor::TYPE_GROUP:
        return Message(*field.message_type());
    }
    return json::object();
  }

  const json& schemas() const { return schemas_; }

 private:
  std::optional<json> WellKnown(const pb::Descriptor& message) {
    const std::string& name = message.full_name();
    if (name == "google.protobuf.Timestamp") {
      return json{{"type", "string"}, {"format", "date-time"}};
    }
    if (name == "google.protobuf.Duration") {
      return json{{"type", "string"}, {"pattern", "^-?[0-9]+(\\.[0-9]+)?s$"}};
    }
    if (name == "google.protobuf.FieldMask") return json{{"type", "string"}};
    if (name == "google.protobuf.Struct") {
      return json{{"type", "object"}, {"additionalProperties", true}};
    }
    if (name == "google.protobuf.Value") return json{{"description", "any JSON value"}};
    if (name == "google.protobuf.ListValue") {
      return json{{"type", "array"}, {"items", json::object()}};
    }
    if (name == "google.protobuf.Empty") return json{{"type", "object"}};
    if (name == "google.protobuf.Any") {
      return json{{"type", "object"},
                  {"properties", {{"@type", {{"type", "string"}}}}},
                  {"additionalProperties", true}};
    }
    if (message.file()->name() == "google/protobuf/wrappers.proto") {
      const pb::FieldDescriptor* value = message.FindFieldByName("value");
      if (value != nullptr) {
        json schema = Value(*value);
        schema["nullable"] = true;
        return schema;
      }
    }
    return std::nullopt;
  }

  json schemas_ = json::object();
  std::set<std::string> building_;
};

// The proto service whose method takes `request` (the operation's tag).
std::string ServiceOf(const pb::Descriptor& request) {
  const pb::FileDescriptor& file = *request.file();
  for (int s = 0; s < file.service_count(); ++s) {
    const pb::ServiceDescriptor& service = *file.service(s);
    for (int m = 0; m < service.method_count(); ++m) {
      if (service.method(m)->input_type() == &request) return service.name();
    }
  }
  return "Other";
}

// The request field a path parameter sets, and its prefix.
std::pair<std::string, std::string> BoundField(const Route& route, const std::string& param) {
  for (const PathBinding& binding : route.bindings) {
    if (binding.param == param) return {binding.field, binding.prefix};
  }
  return {param, ""};
}

bool QueryCapable(const pb::FieldDescriptor& field) {
  if (field.is_map()) return false;
  if (field.type() != pb::FieldDescriptor::TYPE_MESSAGE) return true;
  const pb::Descriptor& type = *field.message_type();
  const std::string& name = type.full_name();
  return name == "google.protobuf.Timestamp" || name == "google.protobuf.Duration" ||
         name == "google.protobuf.FieldMask" ||
         type.file()->name() == "google/protobuf/wrappers.proto";
}

json HeaderSchema(const std::string& name) {
  if (name == "Location") return {{"type", "string"}};
  return {{"type", "integer"}, {"format", "int64"}, {"minimum", 0}};
}

std::string StatusDescription(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 201:
      return "Created";
    case 204:
      return "No Content";
    default:
      return absl::StrCat("HTTP ", status);
  }
}

json ErrorResponse() {
  return {{"description", "Error (401: missing or wrong token, 403: out of scope)"},
          {"content", {{"application/json", {{"schema", Ref("Error")}}}}}};
}

json Operation(const Route& route, SchemaBuilder& schemas) {
  json op = {{"operationId", route.operation},
             {"summary", route.summary},
             {"tags", json::array({ServiceOf(*route.request)})}};
  json parameters = json::array();
  std::set<std::string> path_fields;
  const absl::StatusOr<std::vector<std::string>> params = PatternParams(route.pattern);
  if (params.ok()) {
    for (const std::string& param : *params) {
      const auto [field_name, prefix] = BoundField(route, param);
      path_fields.insert(field_name);
      const pb::FieldDescriptor* field = route.request->FindFieldByName(field_name);
      json p = {{"name", param},
                {"in", "path"},
                {"required", true},
                {"schema", field != nullptr ? schemas.Value(*field) : json{{"type", "string"}}}};
      if (!prefix.empty()) {
        p["description"] = absl::StrCat("sets ", field_name, " = \"", prefix, "{", param, "}\"");
      }
      parameters.push_back(std::move(p));
    }
  }
  if (route.body == BodyKind::kNone) {
    for (int i = 0; i < route.request->field_count(); ++i) {
      const pb::FieldDescriptor& field = *route.request->field(i);
      if (path_fields.count(field.name()) > 0 || !QueryCapable(field)) continue;
      parameters.push_back({{"name", field.name()},
                            {"in", "query"},
                            {"required", false},
                            {"schema", schemas.Field(field)}});
    }
  }
  for (const std::string& header : route.request_headers) {
    parameters.push_back(
        {{"name", header}, {"in", "header"}, {"required", true}, {"schema", HeaderSchema(header)}});
  }
  if (!parameters.empty()) op["parameters"] = std::move(parameters);

  if (route.body == BodyKind::kJson) {
    bool any_body_field = false;
    for (int i = 0; i < route.request->field_count(); ++i) {
      if (path_fields.count(route.request->field(i)->name()) == 0) any_body_field = true;
    }
    op["requestBody"] = {
        {"required", any_body_field},
        {"content", {{"application/json", {{"schema", schemas.Message(*route.request)}}}}}};
  } else if (route.body == BodyKind::kBytes) {
    const std::string type =
        route.body_content_type.empty() ? "application/octet-stream" : route.body_content_type;
    op["requestBody"] = {
        {"required", true},
        {"content", {{type, {{"schema", {{"type", "string"}, {"format", "binary"}}}}}}}};
  }

  json success = {{"description", StatusDescription(route.success_status)}};
  if (route.response != nullptr) {
    if (route.streaming) {
      success["description"] = absl::StrCat("A stream of ", route.response->full_name(),
                                            ", one JSON document a line (newline-delimited JSON)");
      success["content"] = {
          {"application/x-ndjson", {{"schema", schemas.Message(*route.response)}}}};
    } else {
      success["content"] = {{"application/json", {{"schema", schemas.Message(*route.response)}}}};
    }
  }
  if (!route.response_headers.empty()) {
    json headers = json::object();
    for (const std::string& header : route.response_headers) {
      headers[header] = {{"schema", HeaderSchema(header)}};
    }
    success["headers"] = std::move(headers);
  }
  op["responses"] = {{std::to_string(route.success_status), success}, {"default", ErrorResponse()}};
  return op;
}

json PlainOperation(const std::string& id, const std::string& summary, const std::string& type,
                    json schema, bool secured) {
  json op = {
      {"operationId", id},
      {"summary", summary},
      {"tags", json::array({"Server"})},
      {"responses",
       {{"200", {{"description", "OK"}, {"content", {{type, {{"schema", std::move(schema)}}}}}}},
        {"default", ErrorResponse()}}}};
  if (!secured) op["security"] = json::array();
  return op;
}

}  // namespace

json OpenApiDocument(const std::vector<Route>& routes) {
  SchemaBuilder schemas;
  json paths = json::object();
  for (const Route& route : routes) {
    paths[route.pattern][absl::AsciiStrToLower(route.method)] = Operation(route, schemas);
  }
  const json status = {{"type", "object"}, {"properties", {{"status", {{"type", "string"}}}}}};
  paths["/healthz"]["get"] =
      PlainOperation("Healthz", "200 while the process runs.", "application/json", status, false);
  paths["/readyz"]["get"] =
      PlainOperation("Readyz", "200 once the database is migrated and workers run, 503 before.",
                     "application/json", status, false);
  paths["/metrics"]["get"] = PlainOperation("Metrics", "Prometheus metrics (text format 0.0.4).",
                                            "text/plain", {{"type", "string"}}, true);
  paths["/v1/openapi.json"]["get"] =
      PlainOperation("OpenApi", "This document.", "application/json", {{"type", "object"}}, true);

  json components = {{"securitySchemes",
                      {{"bearerAuth",
                        {{"type", "http"},
                         {"scheme", "bearer"},
                         {"description", "An API token: Authorization: Bearer TOKEN"}}}}},
                     {"schemas", schemas.schemas()}};
  components["schemas"]["Error"] = {
      {"type", "object"},
      {"properties",
       {{"error",
         {{"type", "object"},
          {"properties",
           {{"code", {{"type", "integer"}, {"description", "HTTP status"}}},
            {"status", {{"type", "string"}, {"description", "google.rpc.Code name"}}},
            {"message", {{"type", "string"}}}}}}}}}};

  return {{"openapi", "3.0.3"},
          {"info",
           {{"title", "Orchard4D API"},
            {"version", "v1"},
            {"description",
             "REST/JSON mapping of the orchard.v1 gRPC API (protobuf JSON mapping with proto "
             "field names). Errors: {\"error\":{\"code\",\"status\",\"message\"}}."}}},
          {"servers", json::array({{{"url", "/"}}})},
          {"security", json::array({{{"bearerAuth", json::array()}}})},
          {"paths", std::move(paths)},
          {"components", std::move(components)}};
}

}  // namespace orchard::api
