#include "geometry/rig_calibration.h"

#include <gtest/gtest.h>

#include <fstream>

namespace orchard::geometry {
namespace {

const std::string kRigPath = std::string(ORCHARD_SHARED_DIR) + "/data/orchard-rig/rig.yaml";

TEST(RigCalibrationTest, LoadsTheRealRig) {
  ASSERT_TRUE(std::ifstream(kRigPath).good()) << "no " << kRigPath;
  const absl::StatusOr<RigCalibration> rig = LoadRigCalibration(kRigPath, "2024-07-19");
  ASSERT_TRUE(rig.ok()) << rig.status();
  EXPECT_EQ(rig->camera.width, 2448);
  EXPECT_EQ(rig->camera.height, 2048);
  EXPECT_DOUBLE_EQ(rig->camera.fx, 1421.75);
  EXPECT_DOUBLE_EQ(rig->camera.k1, -0.0233);
  EXPECT_EQ(rig->image_topic, "/spinnaker/image_raw");
  // The camera looks along the body x axis.
  const Eigen::Vector3d optical_axis = rig->body_from_camera.linear().col(2);
  EXPECT_GT(optical_axis.x(), 0.999);
  const absl::StatusOr<RigCalibration> june = LoadRigCalibration(kRigPath, "2024-06-12");
  ASSERT_TRUE(june.ok());
  EXPECT_DOUBLE_EQ(june->camera.fx, 1408.32);
}

TEST(RigCalibrationTest, WrittenYamlReadsBack) {
  RigCalibration rig;
  rig.camera.width = 612;
  rig.camera.height = 512;
  rig.camera.fx = 355.4;
  rig.camera.fy = 355.3;
  rig.camera.cx = 312.6;
  rig.camera.cy = 259.0;
  rig.camera.k1 = -0.0233;
  rig.body_from_camera = MakePoseXyzRpy({0.1, -0.05, -0.08}, 0.1, 0.2, 0.3);
  const absl::StatusOr<RigCalibration> back = ParseRigCalibration(RigCalibrationToYaml(rig));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->camera.width, 612);
  EXPECT_NEAR(back->camera.fx, 355.4, 1e-9);
  EXPECT_NEAR((back->body_from_camera.matrix() - rig.body_from_camera.matrix()).norm(), 0.0, 1e-7);
}

TEST(RigCalibrationTest, RejectsMissingCamera) {
  EXPECT_FALSE(ParseRigCalibration("lidar:\n  model: x\n").ok());
}

}  // namespace
}  // namespace orchard::geometry
