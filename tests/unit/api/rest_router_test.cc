#include "server/api/rest_router.h"

#include <set>
#include <string>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"
#include "orchard/v1/job.pb.h"
#include "orchard/v1/orchard.pb.h"
#include "orchard/v1/query.pb.h"
#include "orchard/v1/session.pb.h"
#include "orchard/v1/upload.pb.h"

namespace orchard::api {
namespace {

namespace v1 = ::orchard::v1;
using ::google::protobuf::util::MessageDifferencer;

const Route& RouteFor(const std::string& method, const std::string& pattern) {
  for (const Route& route : V1Routes()) {
    if (route.method == method && route.pattern == pattern) return route;
  }
  ADD_FAILURE() << "no route " << method << " " << pattern;
  return V1Routes().front();
}

const google::protobuf::FieldDescriptor& Field(const google::protobuf::Descriptor* message,
                                               const std::string& name) {
  const google::protobuf::FieldDescriptor* field = message->FindFieldByName(name);
  EXPECT_NE(field, nullptr) << name;
  return *field;
}

// --- path matching -----------------------------------------------------------

TEST(MatchPathTest, LiteralsAndParameters) {
  EXPECT_EQ(MatchPath("/v1/orchards", "/v1/orchards"), PathParams{});
  EXPECT_EQ(MatchPath("/v1/orchards/{name}", "/v1/orchards/north-block"),
            (PathParams{{"name", "north-block"}}));
  EXPECT_EQ(MatchPath("/v1/orchards/{orchard}/counts", "/v1/orchards/o1/counts"),
            (PathParams{{"orchard", "o1"}}));
  EXPECT_FALSE(MatchPath("/v1/orchards", "/v1/orchards/").has_value());
  EXPECT_FALSE(MatchPath("/v1/orchards/{name}", "/v1/orchards/").has_value());
  EXPECT_FALSE(MatchPath("/v1/orchards/{name}", "/v1/orchards").has_value());
  EXPECT_FALSE(MatchPath("/v1/orchards/{name}", "/v1/orchards/a/b").has_value());
  EXPECT_FALSE(MatchPath("/v1/orchards/{orchard}/counts", "/v1/orchards/o1/fruits").has_value());
  EXPECT_FALSE(MatchPath("/v1/orchards", "v1/orchards").has_value());
}

TEST(MatchPathTest, CustomVerbSuffix) {
  EXPECT_EQ(MatchPath("/v1/jobs/{id}:cancel", "/v1/jobs/j42:cancel"), (PathParams{{"id", "j42"}}));
  EXPECT_FALSE(MatchPath("/v1/jobs/{id}:cancel", "/v1/jobs/:cancel").has_value());
  EXPECT_FALSE(MatchPath("/v1/jobs/{id}:cancel", "/v1/jobs/j42:watch").has_value());
  // A plain parameter leaves custom verbs to their routes.
  EXPECT_FALSE(MatchPath("/v1/jobs/{id}", "/v1/jobs/j42:watch").has_value());
}

TEST(MatchPathTest, PatternParams) {
  EXPECT_EQ(*PatternParams("/v1/orchards/{orchard}/counts"), std::vector<std::string>{"orchard"});
  EXPECT_EQ(*PatternParams("/v1/jobs/{id}:watch"), std::vector<std::string>{"id"});
  EXPECT_FALSE(PatternParams("/v1/jobs/{id").ok());
  EXPECT_FALSE(PatternParams("/v1/jobs/{}").ok());
  EXPECT_FALSE(PatternParams("/v1/jobs/{a}{b}").ok());
  EXPECT_FALSE(PatternParams("v1/jobs").ok());
}

TEST(FindRouteTest, PicksMethodAndReportsAllowed) {
  RouteLookup get = FindRoute(V1Routes(), "GET", "/v1/jobs/7");
  ASSERT_NE(get.route, nullptr);
  EXPECT_EQ(get.route->id, RouteId::kGetJob);
  EXPECT_EQ(get.params, (PathParams{{"id", "7"}}));

  RouteLookup watch = FindRoute(V1Routes(), "GET", "/v1/jobs/7:watch");
  ASSERT_NE(watch.route, nullptr);
  EXPECT_EQ(watch.route->id, RouteId::kWatchJob);

  RouteLookup cancel = FindRoute(V1Routes(), "POST", "/v1/jobs/7:cancel");
  ASSERT_NE(cancel.route, nullptr);
  EXPECT_EQ(cancel.route->id, RouteId::kCancelJob);

  RouteLookup wrong_method = FindRoute(V1Routes(), "PUT", "/v1/sessions/s1");
  EXPECT_EQ(wrong_method.route, nullptr);
  EXPECT_EQ(wrong_method.allowed, (std::vector<std::string>{"DELETE", "GET", "HEAD"}));

  RouteLookup unknown = FindRoute(V1Routes(), "GET", "/v1/nothing");
  EXPECT_EQ(unknown.route, nullptr);
  EXPECT_TRUE(unknown.allowed.empty());
}

TEST(FindRouteTest, HeadUsesItsOwnRouteElseGet) {
  RouteLookup upload = FindRoute(V1Routes(), "HEAD", "/v1/uploads/u1");
  ASSERT_NE(upload.route, nullptr);
  EXPECT_EQ(upload.route->id, RouteId::kGetUploadOffset);
  RouteLookup orchards = FindRoute(V1Routes(), "HEAD", "/v1/orchards");
  ASSERT_NE(orchards.route, nullptr);
  EXPECT_EQ(orchards.route->id, RouteId::kListOrchards);
}

TEST(RouteTableTest, EveryRouteIsWellFormedAndUnique) {
  std::set<std::string> labels;
  std::set<std::string> operations;
  std::set<RouteId> ids;
  for (const Route& route : V1Routes()) {
    SCOPED_TRACE(route.Label());
    EXPECT_TRUE(labels.insert(route.Label()).second);
    EXPECT_TRUE(operations.insert(route.operation).second);
    EXPECT_TRUE(ids.insert(route.id).second);
    EXPECT_TRUE(route.pattern.rfind("/v1/", 0) == 0);
    ASSERT_NE(route.request, nullptr);
    absl::StatusOr<std::vector<std::string>> params = PatternParams(route.pattern);
    ASSERT_TRUE(params.ok()) << params.status();
    // Every path parameter sets a singular field of the request.
    for (const std::string& param : *params) {
      std::string field = param;
      for (const PathBinding& binding : route.bindings) {
        if (binding.param == param) field = binding.field;
      }
      const google::protobuf::FieldDescriptor* f = route.request->FindFieldByName(field);
      ASSERT_NE(f, nullptr) << param;
      EXPECT_FALSE(f->is_repeated());
    }
    if (route.streaming) {
      EXPECT_NE(route.response, nullptr);
    }
    if (route.success_status == 204 || route.method == "HEAD") {
      EXPECT_EQ(route.response, nullptr);
    }
  }
  EXPECT_EQ(V1Routes().size(), 23u);
}

// --- query parameter conversion ----------------------------------------------

TEST(QueryValueToJsonTest, ConvertsByFieldType) {
  const auto* jobs = v1::ListJobsRequest::descriptor();
  EXPECT_EQ(*QueryValueToJson(Field(jobs, "page_size"), "page_size", "25"), nlohmann::json(25));
  EXPECT_EQ(*QueryValueToJson(Field(jobs, "state"), "state", "JOB_STATE_RUNNING"),
            nlohmann::json("JOB_STATE_RUNNING"));
  EXPECT_EQ(*QueryValueToJson(Field(jobs, "state"), "state", "2"),
            nlohmann::json("JOB_STATE_RUNNING"));
  EXPECT_EQ(*QueryValueToJson(Field(jobs, "orchard"), "orchard", "north"), nlohmann::json("north"));
  const auto* upload = v1::CreateUploadRequest::descriptor();
  EXPECT_EQ(*QueryValueToJson(Field(upload, "size_bytes"), "size_bytes", "68719476736"),
            nlohmann::json("68719476736"));  // int64 as a JSON string
  const auto* orchard = v1::CreateOrchardRequest::descriptor();
  EXPECT_EQ(*QueryValueToJson(Field(orchard, "allow_existing"), "allow_existing", "true"),
            nlohmann::json(true));
  EXPECT_EQ(*QueryValueToJson(Field(orchard, "allow_existing"), "allow_existing", "0"),
            nlohmann::json(false));
  const auto* link = v1::IdentityLink::descriptor();
  EXPECT_EQ(*QueryValueToJson(Field(link, "confidence"), "confidence", "0.5"), nlohmann::json(0.5));
  EXPECT_EQ(*QueryValueToJson(Field(link, "confidence"), "confidence", "inf"),
            nlohmann::json("Infinity"));
}

TEST(QueryValueToJsonTest, BadValuesNameTheParameter) {
  const auto* jobs = v1::ListJobsRequest::descriptor();
  for (const char* bad : {"abc", "", "1.5", "99999999999", "12abc"}) {
    absl::StatusOr<nlohmann::json> v = QueryValueToJson(Field(jobs, "page_size"), "page_size", bad);
    ASSERT_FALSE(v.ok()) << bad;
    EXPECT_EQ(v.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(v.status().message().find("page_size"), std::string::npos) << v.status();
  }
  absl::StatusOr<nlohmann::json> state = QueryValueToJson(Field(jobs, "state"), "state", "DONE");
  ASSERT_FALSE(state.ok());
  EXPECT_NE(state.status().message().find("JOB_STATE_SUCCEEDED"), std::string::npos)
      << state.status();  // lists the valid names
  EXPECT_FALSE(QueryValueToJson(Field(jobs, "state"), "state", "77").ok());
  const auto* orchard = v1::CreateOrchardRequest::descriptor();
  EXPECT_FALSE(QueryValueToJson(Field(orchard, "allow_existing"), "allow_existing", "yes").ok());
  const auto* job = v1::Job::descriptor();
  EXPECT_FALSE(QueryValueToJson(Field(job, "progress"), "progress", "x").ok());
}

// --- building requests -------------------------------------------------------

TEST(BuildRequestTest, QueryParametersByType) {
  const Route& route = RouteFor("GET", "/v1/sessions");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> request = BuildRequest(
      route, {}, {{"orchard", "north"}, {"page_size", "10"}, {"page_token", "abc"}}, "");
  ASSERT_TRUE(request.ok()) << request.status();
  const auto& typed = static_cast<const v1::ListSessionsRequest&>(**request);
  EXPECT_EQ(typed.orchard(), "north");
  EXPECT_EQ(typed.page_size(), 10);
  EXPECT_EQ(typed.page_token(), "abc");
}

TEST(BuildRequestTest, JsonNamesWorkInQueries) {
  const Route& route = RouteFor("GET", "/v1/sessions");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> request =
      BuildRequest(route, {}, {{"pageSize", "7"}}, "");
  ASSERT_TRUE(request.ok()) << request.status();
  EXPECT_EQ(static_cast<const v1::ListSessionsRequest&>(**request).page_size(), 7);
}

TEST(BuildRequestTest, BadNumberIsInvalidArgumentNamingTheField) {
  const Route& route = RouteFor("GET", "/v1/sessions");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> request =
      BuildRequest(route, {}, {{"page_size", "ten"}}, "");
  ASSERT_FALSE(request.ok());
  EXPECT_EQ(request.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(request.status().message().find("page_size"), std::string::npos) << request.status();
}

TEST(BuildRequestTest, UnknownQueryParameterIsNamed) {
  const Route& route = RouteFor("GET", "/v1/sessions");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> request =
      BuildRequest(route, {}, {{"orchad", "north"}}, "");
  ASSERT_FALSE(request.ok());
  EXPECT_EQ(request.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(request.status().message().find("orchad"), std::string::npos) << request.status();
}

TEST(BuildRequestTest, RepeatedSingularParameterIsRejected) {
  const Route& route = RouteFor("GET", "/v1/sessions");
  EXPECT_FALSE(BuildRequest(route, {}, {{"page_size", "1"}, {"page_size", "2"}}, "").ok());
}

TEST(BuildRequestTest, JsonBodyWithTypoIsRejectedNamingTheField) {
  const Route& route = RouteFor("POST", "/v1/orchards");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> request =
      BuildRequest(route, {}, {}, R"({"name":"north","allow_exisitng":true})");
  ASSERT_FALSE(request.ok());
  EXPECT_EQ(request.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(request.status().message().find("allow_exisitng"), std::string::npos)
      << request.status();

  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> not_json =
      BuildRequest(route, {}, {}, "{name:");
  ASSERT_FALSE(not_json.ok());
  EXPECT_EQ(not_json.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(BuildRequest(route, {}, {}, "[1,2]").ok());
}

TEST(BuildRequestTest, BodyQueryAndPathMerge) {
  const Route& create = RouteFor("POST", "/v1/sessions");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> session = BuildRequest(
      create, {}, {{"row", "R2"}},
      R"({"orchard":"north","date":"2024-06-12","row":"R1","uploads":["uploads/a","uploads/b"]})");
  ASSERT_TRUE(session.ok()) << session.status();
  const auto& typed = static_cast<const v1::CreateSessionRequest&>(**session);
  EXPECT_EQ(typed.orchard(), "north");
  EXPECT_EQ(typed.row(), "R2");  // the query replaces the body's value
  EXPECT_EQ(typed.uploads_size(), 2);

  // The path wins over body and query.
  const Route& cancel = RouteFor("POST", "/v1/jobs/{id}:cancel");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> job =
      BuildRequest(cancel, {{"id", "j1"}}, {{"id", "j2"}}, R"({"id":"j3"})");
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ(static_cast<const v1::CancelJobRequest&>(**job).id(), "j1");

  // An empty body is an empty message.
  EXPECT_TRUE(BuildRequest(cancel, {{"id", "j1"}}, {}, "  \n").ok());
}

TEST(BuildRequestTest, PathParametersAndBindings) {
  const Route& counts = RouteFor("GET", "/v1/orchards/{orchard}/counts");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> request = BuildRequest(
      counts, {{"orchard", "north"}}, {{"group_by", "COUNT_GROUP_BY_TREE"}, {"session", "s1"}}, "");
  ASSERT_TRUE(request.ok()) << request.status();
  const auto& typed = static_cast<const v1::GetCountsRequest&>(**request);
  EXPECT_EQ(typed.orchard(), "north");
  EXPECT_EQ(typed.session(), "s1");
  EXPECT_EQ(typed.group_by(), v1::COUNT_GROUP_BY_TREE);

  const Route& head = RouteFor("HEAD", "/v1/uploads/{id}");
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> upload =
      BuildRequest(head, {{"id", "abc123"}}, {}, "");
  ASSERT_TRUE(upload.ok()) << upload.status();
  EXPECT_EQ(static_cast<const v1::QueryWriteStatusRequest&>(**upload).resource_name(),
            "uploads/abc123");
}

TEST(BuildRequestTest, GetRoutesIgnoreBodies) {
  const Route& route = RouteFor("GET", "/v1/orchards");
  EXPECT_TRUE(BuildRequest(route, {}, {}, "not json at all").ok());
}

TEST(LengthHeaderTest, ParsesNonNegativeIntegers) {
  EXPECT_EQ(*ParseLengthHeader("Upload-Offset", "1048576"), 1048576);
  EXPECT_EQ(*ParseLengthHeader("Upload-Offset", " 0 "), 0);
  for (const char* bad : {"", "-1", "1e3", "abc", "99999999999999999999"}) {
    absl::StatusOr<int64_t> v = ParseLengthHeader("Upload-Offset", bad);
    ASSERT_FALSE(v.ok()) << bad;
    EXPECT_NE(v.status().message().find("Upload-Offset"), std::string::npos);
  }
}

// --- JSON mapping ------------------------------------------------------------

TEST(JsonTest, PrintsProtoNamesAndDefaultsAndRoundTrips) {
  v1::Job job;
  job.set_id("j1");
  job.set_kind(v1::JOB_KIND_LOCALIZE);
  job.set_state(v1::JOB_STATE_RUNNING);
  job.mutable_progress()->set_stage("fuse");
  job.mutable_progress()->set_fraction(0.25);
  job.mutable_create_time()->set_seconds(1718150400);
  (*job.mutable_result()->mutable_fields())["fruits"].set_number_value(12);
  absl::StatusOr<std::string> text = MessageToJson(job);
  ASSERT_TRUE(text.ok()) << text.status();
  const nlohmann::json json = nlohmann::json::parse(*text);
  EXPECT_EQ(json["state"], "JOB_STATE_RUNNING");
  EXPECT_EQ(json["progress"]["stage"], "fuse");
  EXPECT_EQ(json["create_time"], "2024-06-12T00:00:00Z");
  EXPECT_EQ(json["attempts"], 0);  // primitive defaults are printed
  EXPECT_EQ(json["cancel_requested"], false);
  EXPECT_TRUE(json.contains("session"));
  EXPECT_FALSE(json.contains("createTime"));  // proto names, not JSON names
  EXPECT_EQ(json["result"]["fruits"], 12);

  v1::Job back;
  ASSERT_TRUE(JsonToMessage(*text, &back).ok());
  EXPECT_TRUE(MessageDifferencer::Equals(job, back));
}

TEST(JsonTest, Int64AsStringsAndUnknownFieldsRejected) {
  v1::Upload upload;
  upload.set_name("uploads/u1");
  upload.set_size_bytes(int64_t{5} << 33);
  absl::StatusOr<std::string> text = MessageToJson(upload);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(nlohmann::json::parse(*text)["size_bytes"], "42949672960");
  v1::Upload back;
  EXPECT_TRUE(JsonToMessage(R"({"size_bytes": 42949672960})", &back).ok());
  EXPECT_EQ(back.size_bytes(), int64_t{5} << 33);
  absl::Status unknown = JsonToMessage(R"({"sizeBytes": 1, "colour": "red"})", &back);
  EXPECT_EQ(unknown.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.message().find("colour"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace orchard::api
