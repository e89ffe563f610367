// Copyright 2024 Orchard4D authors.
//
// The frame source's message conversions (CameraInfo, TFMessage, Odometry,
// Imu, NavSatFix), its image/mask pairing and its per-topic stamp checks.

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/bag/calibration_messages.h"
#include "server/bag/frame_pairing.h"
#include "server/bag/navigation_messages.h"
#include "server/bag/stamp_order.h"

namespace orchard::bag {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

sensor_msgs::CameraInfo PlumbBob() {
  sensor_msgs::CameraInfo info;
  info.width = 490;
  info.height = 410;
  info.distortion_model = "plumb_bob";
  info.D = {-0.1, 0.05, 0.001, -0.002, 0.0};
  info.K = {281.7, 0, 249.8, 0, 281.5, 206.4, 0, 0, 1};
  return info;
}

TEST(CameraInfoTest, PlumbBobBecomesACameraModel) {
  absl::StatusOr<geometry::CameraModel> camera = CameraModelFromInfo(PlumbBob());
  ASSERT_TRUE(camera.ok()) << camera.status();
  EXPECT_EQ(camera->width, 490);
  EXPECT_EQ(camera->height, 410);
  EXPECT_DOUBLE_EQ(camera->fx, 281.7);
  EXPECT_DOUBLE_EQ(camera->fy, 281.5);
  EXPECT_DOUBLE_EQ(camera->cx, 249.8);
  EXPECT_DOUBLE_EQ(camera->cy, 206.4);
  EXPECT_DOUBLE_EQ(camera->k1, -0.1);
  EXPECT_DOUBLE_EQ(camera->k2, 0.05);
  EXPECT_DOUBLE_EQ(camera->p1, 0.001);
  EXPECT_DOUBLE_EQ(camera->p2, -0.002);

  sensor_msgs::CameraInfo undistorted = PlumbBob();
  undistorted.distortion_model = "";
  undistorted.D.clear();
  absl::StatusOr<geometry::CameraModel> plain = CameraModelFromInfo(undistorted);
  ASSERT_TRUE(plain.ok()) << plain.status();
  EXPECT_EQ(plain->k1, 0.0);
}

TEST(CameraInfoTest, UnrepresentableCalibrationsAreErrors) {
  sensor_msgs::CameraInfo k3 = PlumbBob();
  k3.D[4] = 0.01;
  const absl::Status k3_status = CameraModelFromInfo(k3).status();
  EXPECT_TRUE(absl::IsInvalidArgument(k3_status));
  EXPECT_THAT(k3_status.message(), HasSubstr("k3 != 0"));

  sensor_msgs::CameraInfo fisheye = PlumbBob();
  fisheye.distortion_model = "equidistant";
  EXPECT_THAT(CameraModelFromInfo(fisheye).status().message(), HasSubstr("'equidistant'"));

  sensor_msgs::CameraInfo unset = PlumbBob();
  unset.K.fill(0.0);
  EXPECT_THAT(CameraModelFromInfo(unset).status().message(), HasSubstr("not a usable"));

  sensor_msgs::CameraInfo binned = PlumbBob();
  binned.binning_x = 2;
  EXPECT_TRUE(absl::IsInvalidArgument(CameraModelFromInfo(binned).status()));
}

TEST(StaticTransformTest, EachTransformWithFramesAndPose) {
  tf2_msgs::TFMessage message;
  geometry_msgs::TransformStamped a;
  a.header.frame_id = "/body";
  a.child_frame_id = "camera";
  a.transform.translation.x = 0.115;
  a.transform.translation.y = -0.048;
  a.transform.translation.z = -0.082;
  a.transform.rotation.w = 2.0;  // not normalised: normalised here
  message.transforms.push_back(a);
  geometry_msgs::TransformStamped b;
  b.header.frame_id = "os_sensor";
  b.child_frame_id = "os_imu";
  b.transform.rotation.z = std::sqrt(0.5);
  b.transform.rotation.w = std::sqrt(0.5);
  message.transforms.push_back(b);

  absl::StatusOr<std::vector<StaticTransform>> transforms = StaticTransformsFromTf(message);
  ASSERT_TRUE(transforms.ok()) << transforms.status();
  ASSERT_EQ(transforms->size(), 2u);
  EXPECT_EQ((*transforms)[0].parent, "body");
  EXPECT_EQ((*transforms)[0].child, "camera");
  EXPECT_TRUE((*transforms)[0].parent_from_child.translation().isApprox(
      Eigen::Vector3d(0.115, -0.048, -0.082)));
  EXPECT_TRUE((*transforms)[0].parent_from_child.linear().isApprox(Eigen::Matrix3d::Identity()));
  // 90 degrees about z: child x is parent y.
  EXPECT_TRUE(((*transforms)[1].parent_from_child.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY()));

  message.transforms[1].transform.rotation = geometry_msgs::Quaternion();
  message.transforms[1].transform.rotation.w = 0.0;
  EXPECT_TRUE(absl::IsInvalidArgument(StaticTransformsFromTf(message).status()));
}

TEST(NavigationMessagesTest, OdometryImuAndGps) {
  nav_msgs::Odometry odometry;
  odometry.header.stamp = ros::Time(100, 250000000);
  odometry.pose.pose.position.x = 1.5;
  odometry.pose.pose.position.z = -2.0;
  odometry.pose.pose.orientation.z = std::sin(0.25);
  odometry.pose.pose.orientation.w = std::cos(0.25);
  absl::StatusOr<fusion::PoseSample> pose = PoseFromOdometry(odometry);
  ASSERT_TRUE(pose.ok()) << pose.status();
  EXPECT_DOUBLE_EQ(pose->stamp_s, 100.25);
  EXPECT_TRUE(pose->map_from_body.translation().isApprox(Eigen::Vector3d(1.5, 0, -2)));
  EXPECT_NEAR(geometry::YawOf(pose->map_from_body), 0.5, 1e-12);
  odometry.pose.pose.orientation.w = NAN;
  EXPECT_TRUE(absl::IsDataLoss(PoseFromOdometry(odometry).status()));

  sensor_msgs::Imu imu;
  imu.header.stamp = ros::Time(7, 0);
  imu.orientation_covariance[0] = -1.0;
  imu.angular_velocity.y = 0.3;
  imu.linear_acceleration.z = 9.81;
  absl::StatusOr<ImuSample> sample = ImuFromMessage(imu);
  ASSERT_TRUE(sample.ok()) << sample.status();
  EXPECT_EQ(sample->angular_velocity, Eigen::Vector3d(0, 0.3, 0));
  EXPECT_EQ(sample->linear_acceleration, Eigen::Vector3d(0, 0, 9.81));
  EXPECT_FALSE(sample->orientation.has_value());
  imu.orientation_covariance[0] = 0.01;
  imu.orientation.w = 1.0;
  EXPECT_TRUE(ImuFromMessage(imu)->orientation.has_value());

  sensor_msgs::NavSatFix fix;
  fix.header.stamp = ros::Time(9, 0);
  fix.header.frame_id = "gps_link";
  fix.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
  fix.latitude = 40.15;
  fix.longitude = -76.3;
  fix.altitude = 110.0;
  fix.position_covariance = {0.25, 0, 0, 0, 0.25, 0, 0, 0, 1.0};
  fix.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
  absl::StatusOr<GpsFix> gps = GpsFromMessage(fix);
  ASSERT_TRUE(gps.ok()) << gps.status();
  EXPECT_DOUBLE_EQ(gps->latitude_deg, 40.15);
  EXPECT_EQ(gps->frame_id, "gps_link");
  EXPECT_DOUBLE_EQ(gps->position_covariance[8], 1.0);
  EXPECT_EQ(gps->covariance_type, 2);
  fix.latitude = 95.0;  // a receiver's garbage: skipped, not passed on
  EXPECT_TRUE(absl::IsNotFound(GpsFromMessage(fix).status()));
  fix.latitude = 40.15;
  fix.status.status = sensor_msgs::NavSatStatus::STATUS_NO_FIX;
  EXPECT_TRUE(absl::IsNotFound(GpsFromMessage(fix).status()));
}

PendingPayload Payload(double stamp) {
  return {stamp, [stamp] { return absl::StatusOr<cv::Mat>(cv::Mat(1, 1, CV_64F, stamp)); }};
}

struct Delivered {
  double image;
  double mask;  // -1: none
  bool operator==(const Delivered& o) const { return image == o.image && mask == o.mask; }
};

std::vector<Delivered> Take(FramePairer& pairer) {
  std::vector<Delivered> out;
  while (!pairer.ready().empty()) {
    const FramePair& pair = pairer.ready().front();
    out.push_back({pair.image.stamp_s, pair.mask ? pair.mask->stamp_s : -1.0});
    pairer.ready().pop_front();
  }
  return out;
}

TEST(FramePairerTest, PairsInEitherOrderWithinTheGap) {
  FramePairer pairer(0.02, true, 8);
  pairer.AddImage(Payload(1.0));
  EXPECT_TRUE(Take(pairer).empty());  // waits for its mask
  pairer.AddMask(Payload(1.005));
  EXPECT_THAT(Take(pairer), ElementsAre(Delivered{1.0, 1.005}));
  pairer.AddMask(Payload(1.2));  // before its image
  EXPECT_TRUE(Take(pairer).empty());
  pairer.AddImage(Payload(1.2));
  EXPECT_THAT(Take(pairer), ElementsAre(Delivered{1.2, 1.2}));
  pairer.Finish();
  EXPECT_TRUE(Take(pairer).empty());
  EXPECT_THAT(pairer.TakeUnmatchedMasks(), ::testing::IsEmpty());
}

TEST(FramePairerTest, GivesUpImagesAndMasksThatCannotMatch) {
  FramePairer pairer(0.02, true, 8);
  pairer.AddImage(Payload(1.0));
  pairer.AddImage(Payload(1.2));
  pairer.AddMask(Payload(1.2));   // 1.0's mask will not come: it goes first, unmatched
  pairer.AddMask(Payload(1.3));   // no image yet
  pairer.AddImage(Payload(1.5));  // the 1.3 mask can match nothing later
  pairer.AddMask(Payload(1.51));
  pairer.AddImage(Payload(1.7));
  pairer.Finish();
  const std::vector<Delivered> frames = Take(pairer);
  EXPECT_THAT(frames, ElementsAre(Delivered{1.0, -1.0}, Delivered{1.2, 1.2}, Delivered{1.5, 1.51},
                                  Delivered{1.7, -1.0}));
  EXPECT_THAT(pairer.TakeUnmatchedMasks(), ElementsAre(1.3));
}

TEST(FramePairerTest, BoundedWaitAndNoMasks) {
  FramePairer pairer(0.02, true, 2);
  for (int i = 0; i < 5; ++i) pairer.AddImage(Payload(i));
  EXPECT_EQ(Take(pairer).size(), 3u);  // two wait at most
  EXPECT_EQ(pairer.pending_images(), 2u);

  FramePairer without(0.02, false, 2);
  without.AddImage(Payload(3.0));
  EXPECT_THAT(Take(without), ElementsAre(Delivered{3.0, -1.0}));
}

TEST(StampOrderTest, ForwardDuplicateOutOfOrderAndJumps) {
  StampOrder order(1.0);
  EXPECT_EQ(order.Check(10.0), StampVerdict::kFirst);
  EXPECT_EQ(order.Check(10.1), StampVerdict::kForward);
  EXPECT_EQ(order.Check(10.1), StampVerdict::kDuplicate);
  EXPECT_EQ(order.Check(10.05), StampVerdict::kOutOfOrder);
  EXPECT_EQ(order.Check(5.0), StampVerdict::kClockJump);
  EXPECT_EQ(order.latest(), 10.1);  // skipped stamps do not move it
  EXPECT_EQ(order.Check(10.2), StampVerdict::kForward);
  EXPECT_EQ(order.Check(20.0), StampVerdict::kForwardJump);
  EXPECT_TRUE(Accepted(StampVerdict::kForwardJump));
  EXPECT_FALSE(Accepted(StampVerdict::kClockJump));
}

}  // namespace
}  // namespace orchard::bag
