// Copyright 2024 Orchard4D authors.

#include "server/bag/inspect_report.h"

#include <algorithm>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/unit/bag/test_bag_writer.h"

namespace orchard::bag {
namespace {

using ::orchard::bag::testing::CompleteRigStreams;
using ::orchard::bag::testing::MessageKind;
using ::orchard::bag::testing::TempPath;
using ::orchard::bag::testing::TestStream;
using ::orchard::bag::testing::WriteFile;
using ::orchard::bag::testing::WriteTestBag;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

std::string CompleteBag() {
  const std::string path = TempPath("report.bag");
  WriteTestBag(path, CompleteRigStreams());
  return path;
}

std::string BagWithoutOdometry() {
  std::vector<TestStream> streams;
  for (const TestStream& s : CompleteRigStreams()) {
    if (s.topic != "/Odometry") streams.push_back(s);
  }
  const std::string path = TempPath("no-odometry.bag");
  WriteTestBag(path, streams);
  return path;
}

TEST(RunInspectTest, TextReportOfAProcessableBag) {
  const std::string bag = CompleteBag();
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(RunInspect({bag}, "", false, out, err), kInspectOk);
  EXPECT_THAT(err.str(), IsEmpty());
  EXPECT_THAT(out.str(), AllOf(HasSubstr("bag: " + bag), HasSubstr("format 2.0"),
                               HasSubstr("/ouster/points"), HasSubstr("sensor_msgs/PointCloud2"),
                               HasSubstr("10.00"),    // rate
                               HasSubstr("1.990 s"),  // duration
                               HasSubstr("LiDAR source: points; segmentation: masks"),
                               HasSubstr("result: can be processed")));
  EXPECT_THAT(out.str(), Not(HasSubstr("warnings:")));
}

TEST(RunInspectTest, UnprocessableBagExitsNonZeroWithAOneLineError) {
  const std::string bag = BagWithoutOdometry();
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(RunInspect({bag}, "", false, out, err), kInspectUnprocessable);
  EXPECT_THAT(out.str(), AllOf(HasSubstr("errors:"), HasSubstr("/Odometry"),
                               HasSubstr("CANNOT be processed")));
  EXPECT_THAT(err.str(), AllOf(HasSubstr("orchard inspect: " + bag), HasSubstr("/Odometry")));
  const std::string errors = err.str();
  EXPECT_EQ(std::count(errors.begin(), errors.end(), '\n'), 1);
}

TEST(RunInspectTest, JsonIsOneDocumentForAllBags) {
  const std::string good = CompleteBag();
  const std::string garbage = TempPath("garbage.bag");
  WriteFile(garbage, "this is not a bag at all");
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(RunInspect({good, garbage}, "", true, out, err), kInspectUnprocessable);
  const nlohmann::json doc = nlohmann::json::parse(out.str());
  ASSERT_EQ(doc.at("bags").size(), 2u);
  const nlohmann::json& first = doc["bags"][0];
  EXPECT_EQ(first.at("path"), good);
  EXPECT_EQ(first.at("processable"), true);
  EXPECT_EQ(first.at("message_count"), 303);
  EXPECT_EQ(first.at("lidar_source"), "points");
  EXPECT_EQ(first.at("topics").size(), 8u);
  bool saw_points = false;
  for (const nlohmann::json& topic : first.at("topics")) {
    if (topic.at("name") != "/ouster/points") continue;
    saw_points = true;
    EXPECT_EQ(topic.at("type"), "sensor_msgs/PointCloud2");
    EXPECT_EQ(topic.at("messages"), 20);
    EXPECT_NEAR(topic.at("rate_hz").get<double>(), 10.0, 1e-6);
  }
  EXPECT_TRUE(saw_points);
  EXPECT_EQ(first.at("inputs")[0].at("input"), "lidar_points");
  EXPECT_EQ(first.at("inputs")[0].at("state"), "used");
  const nlohmann::json& second = doc["bags"][1];
  EXPECT_EQ(second.at("processable"), false);
  EXPECT_EQ(second.at("error").at("code"), "INVALID_ARGUMENT");
  EXPECT_THAT(second.at("error").at("message").get<std::string>(), HasSubstr("is not a ROS1 bag"));
  EXPECT_THAT(err.str(), HasSubstr(garbage));
}

TEST(RunInspectTest, CalibrationFileRemapsTopics) {
  const std::string path = TempPath("odom.bag");
  std::vector<TestStream> streams;
  for (TestStream s : CompleteRigStreams()) {
    if (s.topic == "/Odometry") s.topic = "/lio/odometry";
    streams.push_back(s);
  }
  streams.push_back({"/other/odometry", MessageKind::kOdometry, 20, 10.0});
  WriteTestBag(path, streams);

  std::ostringstream out;
  std::ostringstream err;
  // Two odometry topics: discovery cannot choose.
  EXPECT_EQ(RunInspect({path}, "", false, out, err), kInspectUnprocessable);

  const std::string calibration = TempPath("calibration.yaml");
  WriteFile(calibration, "topics:\n  odometry: /lio/odometry\n");
  out.str("");
  err.str("");
  EXPECT_EQ(RunInspect({path}, calibration, false, out, err), kInspectOk) << err.str();
  EXPECT_THAT(out.str(), HasSubstr("/lio/odometry"));
}

TEST(RunInspectTest, UsageErrors) {
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(RunInspect({}, "", false, out, err), kInspectUsageError);
  EXPECT_THAT(err.str(), HasSubstr("no bag"));

  err.str("");
  const std::string calibration = TempPath("bad.yaml");
  WriteFile(calibration, "topics:\n  points: not-a-topic\n");
  EXPECT_EQ(RunInspect({CompleteBag()}, calibration, false, out, err), kInspectUsageError);
  EXPECT_THAT(err.str(), AllOf(HasSubstr(calibration), HasSubstr("points")));
}

TEST(RunInspectTest, MissingBagFileIsReported) {
  const std::string missing = TempPath("missing.bag");
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(RunInspect({missing}, "", false, out, err), kInspectUnprocessable);
  EXPECT_THAT(err.str(), AllOf(HasSubstr(missing), HasSubstr("no such file")));
}

}  // namespace
}  // namespace orchard::bag
