// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_assessment.h"

#include <algorithm>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/unit/bag/test_bag_writer.h"

namespace orchard::bag {
namespace {

using ::orchard::bag::testing::CompleteRigStreams;
using ::orchard::bag::testing::MessageKind;
using ::orchard::bag::testing::TempPath;
using ::orchard::bag::testing::TestStream;
using ::orchard::bag::testing::WriteTestBag;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

std::vector<TestStream> Without(std::vector<TestStream> streams, const std::string& topic) {
  streams.erase(std::remove_if(streams.begin(), streams.end(),
                               [&](const TestStream& s) { return s.topic == topic; }),
                streams.end());
  return streams;
}

std::vector<TestStream> Replacing(std::vector<TestStream> streams, const std::string& topic,
                                  const TestStream& replacement) {
  streams = Without(std::move(streams), topic);
  streams.push_back(replacement);
  return streams;
}

struct Inspected {
  BagSummary summary;
  BagAssessment assessment;
};

Inspected InspectStreams(const std::vector<TestStream>& streams,
                         const SensorProfile& profile = SensorProfile()) {
  const std::string path = TempPath("assess.bag");
  WriteTestBag(path, streams);
  absl::StatusOr<BagSummary> summary = InspectBag(path, profile);
  EXPECT_TRUE(summary.ok()) << summary.status();
  Inspected out{*summary, Assess(*summary, profile)};
  return out;
}

// One warning/error containing all of the pieces.
auto Mentioning(const std::string& a, const std::string& b = "") {
  return Contains(AllOf(HasSubstr(a), HasSubstr(b)));
}

TEST(AssessTest, CompleteRigBagIsProcessableWithoutWarnings) {
  Inspected bag = InspectStreams(CompleteRigStreams());
  const BagAssessment& a = bag.assessment;
  EXPECT_TRUE(a.processable);
  EXPECT_THAT(a.errors, IsEmpty());
  EXPECT_THAT(a.warnings, IsEmpty());
  EXPECT_TRUE(CheckProcessable(a).ok());
  EXPECT_EQ(a.lidar_source, "points");
  EXPECT_EQ(a.segmentation_source, "masks");
  EXPECT_EQ(a.TopicFor(PipelineInput::kLidarPoints), "/ouster/points");
  EXPECT_EQ(a.TopicFor(PipelineInput::kImage), "/spinnaker/image_raw");
  EXPECT_EQ(a.TopicFor(PipelineInput::kOdometry), "/Odometry");
  EXPECT_EQ(a.TopicFor(PipelineInput::kMasks), "/fruit_masks");
  EXPECT_EQ(a.TopicFor(PipelineInput::kLidarPackets), "");
  EXPECT_EQ(a.Input(PipelineInput::kLidarPackets).state, InputState::kMissing);
  EXPECT_EQ(a.inputs.size(), PipelineInputSpecs().size());
  EXPECT_THAT(a.ignored_topics, IsEmpty());
  EXPECT_EQ(a.path, bag.summary.path);
}

TEST(AssessTest, MissingOdometryIsUnprocessableNamingTheTopic) {
  Inspected bag = InspectStreams(Without(CompleteRigStreams(), "/Odometry"));
  const BagAssessment& a = bag.assessment;
  EXPECT_FALSE(a.processable);
  EXPECT_EQ(a.Input(PipelineInput::kOdometry).state, InputState::kMissing);
  EXPECT_THAT(a.errors, Mentioning("/Odometry", "nav_msgs/Odometry"));
  const absl::Status status = CheckProcessable(a);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(status.message(), AllOf(HasSubstr(bag.summary.path), HasSubstr("cannot be processed"),
                                      HasSubstr("/Odometry"), HasSubstr("nav_msgs/Odometry")));
}

TEST(AssessTest, MissingImagesAndPointsAreEachNamed) {
  Inspected bag = InspectStreams(
      Without(Without(CompleteRigStreams(), "/spinnaker/image_raw"), "/ouster/points"));
  const BagAssessment& a = bag.assessment;
  EXPECT_FALSE(a.processable);
  EXPECT_THAT(a.errors, Mentioning("/spinnaker/image_raw", "sensor_msgs/CompressedImage"));
  EXPECT_THAT(a.errors, Mentioning("/ouster/points", "sensor_msgs/PointCloud2"));
  EXPECT_EQ(a.lidar_source, "");
}

TEST(AssessTest, WrongTypeOnPointsTopicIsFlagged) {
  Inspected bag = InspectStreams(Replacing(CompleteRigStreams(), "/ouster/points",
                                           {"/ouster/points", MessageKind::kImage, 20, 10.0}));
  const BagAssessment& a = bag.assessment;
  EXPECT_FALSE(a.processable);
  const InputAssessment& points = a.Input(PipelineInput::kLidarPoints);
  EXPECT_EQ(points.state, InputState::kUnusable);
  EXPECT_EQ(points.topic, "/ouster/points");
  EXPECT_EQ(points.datatype, "sensor_msgs/Image");
  EXPECT_THAT(a.errors, Mentioning("/ouster/points is sensor_msgs/Image",
                                   "expected sensor_msgs/PointCloud2"));
  // A mis-typed topic is never used for another input either.
  EXPECT_EQ(a.TopicFor(PipelineInput::kImage), "/spinnaker/image_raw");
}

TEST(AssessTest, CompressedImagesAreAccepted) {
  Inspected bag =
      InspectStreams(Replacing(CompleteRigStreams(), "/spinnaker/image_raw",
                               {"/spinnaker/image_raw", MessageKind::kCompressedImage, 20, 10.0}));
  EXPECT_TRUE(bag.assessment.processable);
  EXPECT_EQ(bag.assessment.Input(PipelineInput::kImage).datatype, "sensor_msgs/CompressedImage");
}

TEST(AssessTest, MissingOptionalInputsWarn) {
  std::vector<TestStream> streams = CompleteRigStreams();
  for (const char* topic :
       {"/spinnaker/camera_info", "/fruit_masks", "/gps/fix", "/ouster/imu", "/tf_static"}) {
    streams = Without(streams, topic);
  }
  Inspected bag = InspectStreams(streams);
  const BagAssessment& a = bag.assessment;
  EXPECT_TRUE(a.processable);
  EXPECT_EQ(a.segmentation_source, "builtin");
  EXPECT_THAT(a.warnings, Mentioning("/spinnaker/camera_info", "calibration"));
  EXPECT_THAT(a.warnings, Mentioning("/fruit_masks", "built-in segmenter"));
  EXPECT_THAT(a.warnings, Mentioning("/gps/fix", "GPS"));
  EXPECT_THAT(a.warnings, Mentioning("/ouster/imu", "IMU"));
  EXPECT_THAT(a.warnings, Mentioning("/tf_static", "extrinsic"));
}

TEST(AssessTest, CalibrationFileSilencesCalibrationWarnings) {
  SensorProfile profile;
  profile.camera_intrinsics_provided = true;
  profile.extrinsic_provided = true;
  Inspected bag = InspectStreams(
      Without(Without(CompleteRigStreams(), "/spinnaker/camera_info"), "/tf_static"), profile);
  EXPECT_THAT(bag.assessment.warnings, IsEmpty());
}

TEST(AssessTest, DiscoversAUniqueTopicOfTheRightType) {
  Inspected bag = InspectStreams(
      Replacing(CompleteRigStreams(), "/Odometry", {"/odom", MessageKind::kOdometry, 20, 10.0}));
  const BagAssessment& a = bag.assessment;
  EXPECT_TRUE(a.processable);
  const InputAssessment& odometry = a.Input(PipelineInput::kOdometry);
  EXPECT_EQ(odometry.state, InputState::kUsed);
  EXPECT_TRUE(odometry.substituted);
  EXPECT_EQ(odometry.topic, "/odom");
  EXPECT_THAT(a.warnings, Mentioning("using /odom", "/Odometry"));
}

TEST(AssessTest, DiscoveryCanBeTurnedOff) {
  SensorProfile profile;
  profile.discover_topics_by_type = false;
  Inspected bag = InspectStreams(
      Replacing(CompleteRigStreams(), "/Odometry", {"/odom", MessageKind::kOdometry, 20, 10.0}),
      profile);
  EXPECT_FALSE(bag.assessment.processable);
  EXPECT_THAT(bag.assessment.ignored_topics, Contains("/odom"));
}

TEST(AssessTest, AmbiguousCandidatesAreListedNotGuessed) {
  std::vector<TestStream> streams = Without(CompleteRigStreams(), "/spinnaker/image_raw");
  streams.push_back({"/cam0/image_raw", MessageKind::kImage, 20, 10.0});
  streams.push_back({"/cam1/image_raw", MessageKind::kImage, 20, 10.0});
  Inspected bag = InspectStreams(streams);
  const BagAssessment& a = bag.assessment;
  EXPECT_FALSE(a.processable);
  EXPECT_THAT(a.errors, Mentioning("/cam0/image_raw, /cam1/image_raw", "image_topic"));
}

TEST(AssessTest, SameLastNameResolvesAmbiguity) {
  std::vector<TestStream> streams = Without(CompleteRigStreams(), "/spinnaker/image_raw");
  streams.push_back({"/flir/image_raw", MessageKind::kImage, 20, 10.0});
  streams.push_back({"/flir/image_debug", MessageKind::kImage, 20, 10.0});
  Inspected bag = InspectStreams(streams);
  EXPECT_TRUE(bag.assessment.processable);
  EXPECT_EQ(bag.assessment.TopicFor(PipelineInput::kImage), "/flir/image_raw");
}

TEST(AssessTest, RegisteredCloudIsNeverTakenForScans) {
  Inspected bag =
      InspectStreams(Replacing(CompleteRigStreams(), "/ouster/points",
                               {"/cloud_registered", MessageKind::kPointCloud2, 20, 10.0}));
  EXPECT_FALSE(bag.assessment.processable);
  EXPECT_THAT(bag.assessment.ignored_topics, Contains("/cloud_registered"));
}

TEST(AssessTest, UnusualRateWarns) {
  Inspected bag = InspectStreams(Replacing(CompleteRigStreams(), "/ouster/points",
                                           {"/ouster/points", MessageKind::kPointCloud2, 5, 2.0}));
  EXPECT_TRUE(bag.assessment.processable);
  EXPECT_THAT(bag.assessment.warnings,
              Mentioning("/ouster/points at 2 Hz", "outside the usual 5-25 Hz"));
}

TEST(AssessTest, GapInAStreamWarns) {
  std::vector<TestStream> streams = CompleteRigStreams();
  streams = Without(streams, "/Odometry");
  streams.push_back({"/Odometry", MessageKind::kOdometry, 20, 10.0});
  streams.push_back({"/Odometry", MessageKind::kOdometry, 20, 10.0, 5.0});
  Inspected bag = InspectStreams(streams);
  EXPECT_THAT(bag.assessment.warnings,
              Mentioning("/Odometry: no messages for 3.100 s", "1.900 s after the start"));
}

TEST(AssessTest, StreamsThatNeverOverlapAreUnprocessable) {
  std::vector<TestStream> streams = Without(CompleteRigStreams(), "/Odometry");
  streams.push_back({"/Odometry", MessageKind::kOdometry, 20, 10.0, 10.0});
  Inspected bag = InspectStreams(streams);
  EXPECT_FALSE(bag.assessment.processable);
  EXPECT_THAT(bag.assessment.errors, Mentioning("never overlap", "/Odometry"));
}

TEST(AssessTest, DisabledOptionalInputIsNotWarnedAbout) {
  SensorProfile profile;
  profile.gps_topic = "";
  profile.masks_topic = "";
  Inspected bag =
      InspectStreams(Without(Without(CompleteRigStreams(), "/gps/fix"), "/fruit_masks"), profile);
  EXPECT_THAT(bag.assessment.warnings, IsEmpty());
  EXPECT_EQ(bag.assessment.Input(PipelineInput::kGps).state, InputState::kDisabled);
  EXPECT_EQ(bag.assessment.segmentation_source, "builtin");
}

// Summaries built by hand: states a rosbag writer cannot produce.
TEST(AssessTest, ZeroMessageAndMixedTypeTopicsWarn) {
  BagSummary summary;
  summary.path = "hand.bag";
  TopicSummary empty;
  empty.name = "/Odometry";
  empty.datatype = "nav_msgs/Odometry";
  empty.datatypes = {empty.datatype};
  TopicSummary mixed;
  mixed.name = "/ouster/points";
  mixed.datatype = "sensor_msgs/PointCloud2";
  mixed.datatypes = {"sensor_msgs/PointCloud2", "sensor_msgs/Image"};
  mixed.message_count = 10;
  summary.topics = {empty, mixed};
  summary.message_count = 10;
  const BagAssessment a = Assess(summary, SensorProfile());
  EXPECT_FALSE(a.processable);
  EXPECT_THAT(a.warnings, Mentioning("/Odometry has no messages"));
  EXPECT_THAT(a.errors, Mentioning("/Odometry has no messages"));
  EXPECT_THAT(a.warnings, Mentioning("/ouster/points", "several message types"));
  EXPECT_THAT(a.errors, Not(Mentioning("/ouster/points")));
}

}  // namespace
}  // namespace orchard::bag
