// Copyright 2024 Orchard4D authors.

#include "server/bag/sensor_profile.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/bag/sensor_profile_file.h"
#include "tests/unit/bag/test_bag_writer.h"

namespace orchard::bag {
namespace {

using ::orchard::bag::testing::TempPath;
using ::orchard::bag::testing::WriteFile;
using ::testing::Contains;
using ::testing::HasSubstr;

TEST(SensorProfileTest, OrchardRigIsValidAndHasTheRigTopics) {
  const SensorProfile rig = SensorProfile::OrchardRig();
  EXPECT_TRUE(rig.Validate().ok());
  EXPECT_EQ(rig.points_topic, "/ouster/points");
  EXPECT_EQ(rig.image_topic, "/spinnaker/image_raw");
  EXPECT_EQ(rig.camera_info_topic, "/spinnaker/camera_info");
  EXPECT_EQ(rig.imu_topic, "/ouster/imu");
  EXPECT_EQ(rig.gps_topic, "/gps/fix");
  EXPECT_EQ(rig.odometry_topic, "/Odometry");
  EXPECT_EQ(rig.masks_topic, "/fruit_masks");
  EXPECT_EQ(rig.tf_static_topic, "/tf_static");
  EXPECT_EQ(rig.lidar_packets_topic, "/ouster/lidar_packets");
  EXPECT_EQ(rig.lidar_metadata_topic, "/ouster/metadata");
}

TEST(SensorProfileTest, RejectsBadNamesDuplicatesAndMissingRequiredInputs) {
  for (const char* bad : {"ouster/points", "/ouster/", "/a//b", "/a b", "/", "/9lives"}) {
    SensorProfile profile;
    profile.points_topic = bad;
    EXPECT_EQ(profile.Validate().code(), absl::StatusCode::kInvalidArgument) << bad;
  }
  SensorProfile duplicate;
  duplicate.masks_topic = duplicate.image_topic;
  EXPECT_THAT(duplicate.Validate().message(), HasSubstr("/spinnaker/image_raw"));

  SensorProfile no_odometry;
  no_odometry.odometry_topic = "";
  EXPECT_THAT(no_odometry.Validate().message(), HasSubstr("odometry_topic"));

  SensorProfile no_lidar;
  no_lidar.points_topic = "";
  EXPECT_TRUE(no_lidar.Validate().ok());  // packets remain
  no_lidar.lidar_packets_topic = "";
  EXPECT_FALSE(no_lidar.Validate().ok());

  SensorProfile optional_off;
  optional_off.gps_topic = "";
  optional_off.masks_topic = "";
  EXPECT_TRUE(optional_off.Validate().ok());
}

TEST(SensorProfileFileTest, LoadsTheRigYaml) {
  const std::string path = std::string(ORCHARD_SHARED_DIR) + "/data/orchard-rig/rig.yaml";
  absl::StatusOr<SensorProfile> profile = LoadSensorProfile(path);
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_EQ(profile->points_topic, "/ouster/points");
  EXPECT_EQ(profile->imu_topic, "/ouster/imu");
  EXPECT_EQ(profile->image_topic, "/spinnaker/image_raw");
  EXPECT_EQ(profile->odometry_topic, "/Odometry");
  EXPECT_TRUE(profile->camera_intrinsics_provided);
  EXPECT_TRUE(profile->extrinsic_provided);
  EXPECT_THAT(profile->excluded_topics, Contains("/cloud_registered"));
}

TEST(SensorProfileFileTest, ReadsTheSimulatorCalibrationSpelling) {
  const std::string path = TempPath("sim-calibration.yaml");
  WriteFile(path,
            "lidar:\n  points_topic: /ouster/points\n  imu_topic: /ouster/imu\n"
            "camera:\n  topic: /spinnaker/image_raw\n  info_topic: /cam/info\n"
            "  intrinsics: [1421.75, 1421.15, 1251.88, 1037.39]\n"
            "extrinsic_body_to_camera:\n  translation: [0.1, 0, 0]\n"
            "  quaternion_xyzw: [0, 0, 0, 1]\n");
  absl::StatusOr<SensorProfile> profile = LoadSensorProfile(path);
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_EQ(profile->camera_info_topic, "/cam/info");
  EXPECT_TRUE(profile->camera_intrinsics_provided);
  EXPECT_TRUE(profile->extrinsic_provided);
}

TEST(SensorProfileFileTest, YamlOverridesTopics) {
  const std::string path = TempPath("calibration.yaml");
  WriteFile(path,
            "# simulator calibration\n"
            "topics:\n"
            "  points: /sim/points\n"
            "  odometry_topic: \"/sim/odom\"\n"
            "  masks: ~\n"
            "camera:\n"
            "  intrinsics: [1000, 1000, 512, 612]\n");
  absl::StatusOr<SensorProfile> profile = LoadSensorProfile(path);
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_EQ(profile->points_topic, "/sim/points");
  EXPECT_EQ(profile->odometry_topic, "/sim/odom");
  EXPECT_EQ(profile->masks_topic, "");
  EXPECT_EQ(profile->image_topic, "/spinnaker/image_raw");  // untouched
  EXPECT_TRUE(profile->camera_intrinsics_provided);
  EXPECT_FALSE(profile->extrinsic_provided);
}

TEST(SensorProfileFileTest, JsonOverridesTopics) {
  const std::string path = TempPath("calibration.json");
  WriteFile(path,
            R"({"sensor_profile": {"image_topic": "/cam/image",
                                   "gps": null,
                                   "discover_topics_by_type": false},
                "extrinsic": {"translation": [0, 0, 0]}})");
  absl::StatusOr<SensorProfile> profile = LoadSensorProfile(path);
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_EQ(profile->image_topic, "/cam/image");
  EXPECT_EQ(profile->gps_topic, "");
  EXPECT_FALSE(profile->discover_topics_by_type);
  EXPECT_TRUE(profile->extrinsic_provided);
}

TEST(SensorProfileFileTest, ErrorsNameTheFile) {
  const std::string missing = TempPath("missing.yaml");
  EXPECT_EQ(LoadSensorProfile(missing).status().code(), absl::StatusCode::kNotFound);

  const std::string syntax = TempPath("syntax.yaml");
  WriteFile(syntax, "topics:\n  points /no/colon\n");
  absl::Status status = LoadSensorProfile(syntax).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr(syntax));
  EXPECT_THAT(status.message(), HasSubstr("line 2"));

  const std::string conflict = TempPath("conflict.yaml");
  WriteFile(conflict, "points_topic: /a\ntopics:\n  points: /b\n");
  EXPECT_THAT(LoadSensorProfile(conflict).status().message(), HasSubstr("disagree"));

  const std::string invalid = TempPath("invalid.json");
  WriteFile(invalid, R"({"topics": {"odometry": "odom"}})");
  status = LoadSensorProfile(invalid).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("odometry_topic"));

  const std::string broken = TempPath("broken.json");
  WriteFile(broken, "{\"topics\": ");
  EXPECT_EQ(LoadSensorProfile(broken).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace orchard::bag
