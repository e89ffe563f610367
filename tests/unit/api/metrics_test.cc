#include "server/api/metrics.h"

#include <string>

#include "gtest/gtest.h"

namespace orchard::api {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(MetricsTest, CountsRequestsByFrontendMethodAndCode) {
  Metrics metrics;
  metrics.ObserveRequest("rest", "GET /v1/orchards", 200, 0.003);
  metrics.ObserveRequest("rest", "GET /v1/orchards", 200, 0.004);
  metrics.ObserveRequest("grpc", "/orchard.v1.JobService/GetJob", 5, 0.001);
  const std::string text = metrics.Serialize();
  EXPECT_TRUE(Contains(text, "# TYPE orchard_requests_total counter")) << text;
  EXPECT_TRUE(Contains(
      text, R"(orchard_requests_total{code="200",frontend="rest",method="GET /v1/orchards"} 2)"))
      << text;
  EXPECT_TRUE(Contains(
      text,
      R"(orchard_requests_total{code="5",frontend="grpc",method="/orchard.v1.JobService/GetJob"} 1)"))
      << text;
  EXPECT_TRUE(Contains(text, "# TYPE orchard_request_duration_seconds histogram")) << text;
  EXPECT_TRUE(Contains(
      text,
      R"(orchard_request_duration_seconds_count{frontend="rest",method="GET /v1/orchards"} 2)"))
      << text;
}

TEST(MetricsTest, UploadBytesAndJobGaugesViaCallback) {
  Metrics metrics;
  metrics.AddUploadBytes("rest", 1024);
  metrics.AddUploadBytes("rest", 0);  // ignored
  int calls = 0;
  metrics.SetCollectCallback([&calls](Metrics& m) {
    ++calls;
    m.SetJobCount("queued", 3);
    m.SetJobCount("running", 1);
  });
  const std::string text = metrics.Serialize();
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(Contains(text, R"(orchard_upload_bytes_total{frontend="rest"} 1024)")) << text;
  EXPECT_TRUE(Contains(text, R"(orchard_jobs{state="queued"} 3)")) << text;
  EXPECT_TRUE(Contains(text, R"(orchard_jobs{state="running"} 1)")) << text;
  metrics.Serialize();
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace orchard::api
