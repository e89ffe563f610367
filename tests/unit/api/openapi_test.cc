#include "server/api/openapi.h"

#include <set>
#include <string>

#include "absl/strings/ascii.h"
#include "gtest/gtest.h"
#include "server/api/rest_router.h"

namespace orchard::api {
namespace {

using nlohmann::json;

json Document() {
  // Print and parse again: what /v1/openapi.json serves must be valid JSON.
  const std::string text = OpenApiDocument(V1Routes()).dump();
  json parsed = json::parse(text, nullptr, /*allow_exceptions=*/false);
  EXPECT_FALSE(parsed.is_discarded());
  return parsed;
}

void CollectRefs(const json& node, std::set<std::string>* refs) {
  if (node.is_object()) {
    for (const auto& item : node.items()) {
      if (item.key() == "$ref" && item.value().is_string()) {
        refs->insert(item.value().get<std::string>());
      } else {
        CollectRefs(item.value(), refs);
      }
    }
  } else if (node.is_array()) {
    for (const json& element : node) CollectRefs(element, refs);
  }
}

TEST(OpenApiTest, ListsEveryRoute) {
  const json doc = Document();
  ASSERT_TRUE(doc.is_object());
  EXPECT_EQ(doc["openapi"], "3.0.3");
  EXPECT_TRUE(doc["info"].contains("title"));
  EXPECT_TRUE(doc["info"].contains("version"));
  std::set<std::string> operation_ids;
  for (const Route& route : V1Routes()) {
    SCOPED_TRACE(route.Label());
    const std::string method = absl::AsciiStrToLower(route.method);
    ASSERT_TRUE(doc["paths"].contains(route.pattern));
    ASSERT_TRUE(doc["paths"][route.pattern].contains(method));
    const json& op = doc["paths"][route.pattern][method];
    EXPECT_EQ(op["operationId"], route.operation);
    EXPECT_TRUE(operation_ids.insert(route.operation).second);
    EXPECT_TRUE(op["responses"].contains(std::to_string(route.success_status)));
    EXPECT_TRUE(op["responses"].contains("default"));
    // Every path parameter is declared.
    std::set<std::string> declared;
    if (op.contains("parameters")) {
      for (const json& p : op["parameters"]) {
        if (p["in"] == "path") declared.insert(p["name"].get<std::string>());
      }
    }
    const absl::StatusOr<std::vector<std::string>> params = PatternParams(route.pattern);
    ASSERT_TRUE(params.ok());
    for (const std::string& param : *params) {
      EXPECT_EQ(declared.count(param), 1u) << param;
    }
    if (route.body == BodyKind::kJson) {
      EXPECT_TRUE(op.contains("requestBody"));
    }
  }
  size_t operations = 0;
  for (const auto& path : doc["paths"].items()) operations += path.value().size();
  EXPECT_EQ(operations, V1Routes().size() + 4);  // + healthz, readyz, metrics, openapi
}

TEST(OpenApiTest, SchemasAndSecurity) {
  const json doc = Document();
  EXPECT_EQ(doc["components"]["securitySchemes"]["bearerAuth"]["scheme"], "bearer");
  EXPECT_EQ(doc["security"], json::parse(R"([{"bearerAuth":[]}])"));
  EXPECT_EQ(doc["paths"]["/healthz"]["get"]["security"], json::array());
  EXPECT_EQ(doc["paths"]["/readyz"]["get"]["security"], json::array());

  // Every $ref resolves.
  std::set<std::string> refs;
  CollectRefs(doc, &refs);
  EXPECT_FALSE(refs.empty());
  for (const std::string& ref : refs) {
    const std::string prefix = "#/components/schemas/";
    ASSERT_EQ(ref.rfind(prefix, 0), 0u) << ref;
    EXPECT_TRUE(doc["components"]["schemas"].contains(ref.substr(prefix.size()))) << ref;
  }

  // Descriptor-derived schemas follow the JSON mapping.
  const json& schemas = doc["components"]["schemas"];
  const json& job = schemas["orchard.v1.Job"]["properties"];
  EXPECT_EQ(job["state"]["$ref"], "#/components/schemas/orchard.v1.JobState");
  EXPECT_EQ(job["create_time"]["format"], "date-time");
  EXPECT_EQ(job["attempts"]["type"], "integer");
  EXPECT_EQ(schemas["orchard.v1.Upload"]["properties"]["size_bytes"]["type"], "string");
  EXPECT_EQ(schemas["orchard.v1.Fruit"]["properties"]["position"]["type"], "array");
  const json& states = schemas["orchard.v1.JobState"]["enum"];
  EXPECT_NE(std::find(states.begin(), states.end(), "JOB_STATE_SUCCEEDED"), states.end());

  // Query parameters of a list route, typed.
  const json& list_jobs = doc["paths"]["/v1/jobs"]["get"];
  std::set<std::string> query;
  for (const json& p : list_jobs["parameters"]) {
    if (p["in"] == "query") query.insert(p["name"].get<std::string>());
  }
  EXPECT_EQ(query,
            (std::set<std::string>{"orchard", "session", "state", "page_size", "page_token"}));

  // The upload PATCH: raw body, Upload-Offset header, 204 with headers.
  const json& patch = doc["paths"]["/v1/uploads/{id}"]["patch"];
  EXPECT_TRUE(patch["requestBody"]["content"].contains("application/offset+octet-stream"));
  EXPECT_TRUE(patch["responses"]["204"]["headers"].contains("Upload-Offset"));
  const json& watch = doc["paths"]["/v1/jobs/{id}:watch"]["get"];
  EXPECT_TRUE(watch["responses"]["200"]["content"].contains("application/x-ndjson"));
}

}  // namespace
}  // namespace orchard::api
