#include "server/api/http_status.h"

#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace orchard::api {
namespace {

TEST(HttpStatusTest, MapsEveryCanonicalCodeLikeGoogleRpc) {
  const std::vector<std::pair<absl::StatusCode, int>> table = {
      {absl::StatusCode::kOk, 200},
      {absl::StatusCode::kInvalidArgument, 400},
      {absl::StatusCode::kFailedPrecondition, 400},
      {absl::StatusCode::kOutOfRange, 400},
      {absl::StatusCode::kUnauthenticated, 401},
      {absl::StatusCode::kPermissionDenied, 403},
      {absl::StatusCode::kNotFound, 404},
      {absl::StatusCode::kAborted, 409},
      {absl::StatusCode::kAlreadyExists, 409},
      {absl::StatusCode::kResourceExhausted, 429},
      {absl::StatusCode::kCancelled, 499},
      {absl::StatusCode::kDataLoss, 500},
      {absl::StatusCode::kUnknown, 500},
      {absl::StatusCode::kInternal, 500},
      {absl::StatusCode::kUnimplemented, 501},
      {absl::StatusCode::kUnavailable, 503},
      {absl::StatusCode::kDeadlineExceeded, 504},
  };
  EXPECT_EQ(table.size(), 17u);  // all of google.rpc.Code
  for (const auto& [code, http] : table) {
    EXPECT_EQ(HttpStatusFromCode(code), http) << absl::StatusCodeToString(code);
  }
  EXPECT_EQ(HttpStatusFromCode(static_cast<absl::StatusCode>(42)), 500);
}

TEST(HttpStatusTest, ErrorBodyHasCodeStatusAndMessage) {
  const nlohmann::json body =
      nlohmann::json::parse(ErrorBody(absl::NotFoundError("orchard \"x\" not found")));
  EXPECT_EQ(
      body,
      nlohmann::json::parse(
          R"({"error":{"code":404,"status":"NOT_FOUND","message":"orchard \"x\" not found"}})"));
}

TEST(HttpStatusTest, ErrorBodySurvivesInvalidUtf8) {
  const std::string body = ErrorBody(absl::InvalidArgumentError("bad \xff byte"));
  const nlohmann::json parsed = nlohmann::json::parse(body);
  EXPECT_EQ(parsed["error"]["status"], "INVALID_ARGUMENT");
}

TEST(HttpStatusTest, OverrideForTransportErrors) {
  const absl::Status status = WithHttpStatus(absl::InvalidArgumentError("wrong content type"), 415);
  EXPECT_EQ(HttpStatusOf(status), 415);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  const nlohmann::json body = nlohmann::json::parse(ErrorBody(status));
  EXPECT_EQ(body["error"]["code"], 415);
  EXPECT_EQ(body["error"]["status"], "INVALID_ARGUMENT");
  EXPECT_EQ(HttpStatusOf(absl::AbortedError("x")), 409);
  // OK statuses carry no payload.
  EXPECT_EQ(HttpStatusOf(WithHttpStatus(absl::OkStatus(), 415)), 200);
}

}  // namespace
}  // namespace orchard::api
