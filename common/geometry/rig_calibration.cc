#include "geometry/rig_calibration.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "geometry/yaml_subset.h"

namespace orchard::geometry {
namespace {

absl::StatusOr<std::vector<double>> Numbers(const YamlNode* node, size_t size,
                                            const std::string& what) {
  if (node == nullptr) return absl::NotFoundError(absl::StrCat("missing ", what));
  absl::StatusOr<std::vector<double>> values = YamlDoubles(*node);
  if (!values.ok() || values->size() != size) {
    return absl::InvalidArgumentError(absl::StrCat(what, " must be ", size, " numbers"));
  }
  return values;
}

absl::StatusOr<Pose> ParseExtrinsic(const YamlNode* node, const std::string& what) {
  if (node == nullptr) return Pose::Identity();
  absl::StatusOr<std::vector<double>> t =
      Numbers(node->Find("translation"), 3, absl::StrCat(what, ".translation"));
  if (!t.ok()) return t.status();
  absl::StatusOr<std::vector<double>> q =
      Numbers(node->Find("quaternion_xyzw"), 4, absl::StrCat(what, ".quaternion_xyzw"));
  if (!q.ok()) return q.status();
  return MakePose({(*t)[0], (*t)[1], (*t)[2]},
                  Eigen::Quaterniond((*q)[3], (*q)[0], (*q)[1], (*q)[2]));
}

const YamlNode* PickIntrinsics(const YamlNode& camera, const std::string& date) {
  if (const YamlNode* plain = camera.Find("intrinsics")) return plain;
  const YamlNode* by_session = camera.Find("intrinsics_by_session");
  if (by_session == nullptr || by_session->entries.empty()) return nullptr;
  if (const YamlNode* exact = by_session->Find(date)) return exact;
  for (const auto& [session, values] : by_session->entries) {
    if (camera.Find("distortion_" + session) != nullptr) return &values;
  }
  return &by_session->entries.back().second;
}

const YamlNode* PickDistortion(const YamlNode& camera, const std::string& date) {
  if (const YamlNode* plain = camera.Find("distortion")) return plain;
  if (const YamlNode* exact = camera.Find("distortion_" + date)) return exact;
  for (const auto& [key, values] : camera.entries) {
    if (absl::StartsWith(key, "distortion_")) return &values;
  }
  return nullptr;
}

void SetTopic(const YamlNode* section, const char* key, std::string& topic) {
  if (section == nullptr) return;
  const YamlNode* node = section->Find(key);
  if (node != nullptr && node->kind == YamlNode::Kind::kScalar) topic = node->scalar;
}

std::string Format(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.9g", value);
  return buffer;
}

std::string FormatList(const std::vector<double>& values) {
  std::string out = "[";
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ", ";
    out += Format(values[i]);
  }
  return out + "]";
}

std::string ExtrinsicYaml(const std::string& name, const Pose& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d t = pose.translation();
  return absl::StrCat(name, ":\n  translation: ", FormatList({t.x(), t.y(), t.z()}),
                      "\n  quaternion_xyzw: ", FormatList({q.x(), q.y(), q.z(), q.w()}), "\n");
}

}  // namespace

absl::Status RigCalibration::Validate() const {
  if (absl::Status status = camera.Validate(); !status.ok()) return status;
  const auto orthonormal = [](const Pose& pose) {
    return (pose.linear() * pose.linear().transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6;
  };
  if (!orthonormal(body_from_camera) || !orthonormal(body_from_lidar)) {
    return absl::InvalidArgumentError("extrinsic rotations must be orthonormal");
  }
  if (!body_from_camera.translation().allFinite() || !body_from_lidar.translation().allFinite()) {
    return absl::InvalidArgumentError("extrinsic translations must be finite");
  }
  return absl::OkStatus();
}

absl::StatusOr<RigCalibration> ParseRigCalibration(const std::string& yaml_text,
                                                   const std::string& date) {
  absl::StatusOr<YamlNode> root = ParseYaml(yaml_text);
  if (!root.ok()) return root.status();
  const YamlNode* camera = root->Find("camera");
  if (camera == nullptr) return absl::NotFoundError("missing camera section");
  RigCalibration rig;

  absl::StatusOr<std::vector<double>> k =
      Numbers(PickIntrinsics(*camera, date), 4, "camera intrinsics [fx, fy, cx, cy]");
  if (!k.ok()) return k.status();
  rig.camera.fx = (*k)[0];
  rig.camera.fy = (*k)[1];
  rig.camera.cx = (*k)[2];
  rig.camera.cy = (*k)[3];
  if (const YamlNode* d = PickDistortion(*camera, date)) {
    absl::StatusOr<std::vector<double>> dist = Numbers(d, 4, "camera distortion [k1,k2,p1,p2]");
    if (!dist.ok()) return dist.status();
    rig.camera.k1 = (*dist)[0];
    rig.camera.k2 = (*dist)[1];
    rig.camera.p1 = (*dist)[2];
    rig.camera.p2 = (*dist)[3];
  }
  absl::StatusOr<std::vector<double>> wh =
      Numbers(camera->Find("resolution_wh"), 2, "camera.resolution_wh");
  if (!wh.ok()) return wh.status();
  const YamlNode* rotated = camera->Find("rotated_90deg_before_use");
  const bool swap = rotated != nullptr && rotated->scalar == "true";
  rig.camera.width = static_cast<int>(swap ? (*wh)[1] : (*wh)[0]);
  rig.camera.height = static_cast<int>(swap ? (*wh)[0] : (*wh)[1]);
  if (const YamlNode* offset = camera->Find("time_offset_s")) {
    absl::StatusOr<double> value = YamlDouble(*offset);
    if (!value.ok()) return value.status();
    rig.camera_time_offset_s = *value;
  }

  absl::StatusOr<Pose> camera_pose =
      ParseExtrinsic(root->Find("extrinsic_body_to_camera"), "extrinsic_body_to_camera");
  if (!camera_pose.ok()) return camera_pose.status();
  rig.body_from_camera = *camera_pose;
  absl::StatusOr<Pose> lidar_pose =
      ParseExtrinsic(root->Find("extrinsic_body_to_lidar"), "extrinsic_body_to_lidar");
  if (!lidar_pose.ok()) return lidar_pose.status();
  rig.body_from_lidar = *lidar_pose;

  const YamlNode* lidar = root->Find("lidar");
  SetTopic(lidar, "points_topic", rig.points_topic);
  SetTopic(lidar, "imu_topic", rig.imu_topic);
  SetTopic(camera, "topic", rig.image_topic);
  SetTopic(camera, "info_topic", rig.camera_info_topic);
  SetTopic(root->Find("odometry_outputs_used_by_dataset_tools"), "odometry_topic",
           rig.odometry_topic);
  if (absl::Status status = rig.Validate(); !status.ok()) return status;
  return rig;
}

absl::StatusOr<RigCalibration> LoadRigCalibration(const std::string& path,
                                                  const std::string& date) {
  std::ifstream file(path);
  if (!file) return absl::NotFoundError(absl::StrCat("cannot open ", path));
  std::stringstream buffer;
  buffer << file.rdbuf();
  absl::StatusOr<RigCalibration> rig = ParseRigCalibration(buffer.str(), date);
  if (!rig.ok()) {
    return absl::Status(rig.status().code(), absl::StrCat(path, ": ", rig.status().message()));
  }
  return rig;
}

std::string RigCalibrationToYaml(const RigCalibration& rig) {
  const CameraModel& c = rig.camera;
  return absl::StrCat(
      "# LiDAR-camera rig (format of shared/data/orchard-rig/rig.yaml).\n"
      "# Extrinsics are static TF parent -> child: p_parent = R * p_child + t.\n"
      "lidar:\n  points_topic: ",
      rig.points_topic, "\n  imu_topic: ", rig.imu_topic, "\ncamera:\n  topic: ", rig.image_topic,
      "\n  info_topic: ", rig.camera_info_topic, "\n  resolution_wh: [", c.width, ", ", c.height,
      "]\n  rotated_90deg_before_use: false\n"
      "  model: pinhole-radtan\n  intrinsics: ",
      FormatList({c.fx, c.fy, c.cx, c.cy}),
      "        # fx, fy, cx, cy\n  distortion: ", FormatList({c.k1, c.k2, c.p1, c.p2}),
      "        # k1, k2, p1, p2\n  time_offset_s: ", Format(rig.camera_time_offset_s), "\n",
      ExtrinsicYaml("extrinsic_body_to_camera", rig.body_from_camera),
      ExtrinsicYaml("extrinsic_body_to_lidar", rig.body_from_lidar),
      "odometry_outputs_used_by_dataset_tools:\n  odometry_topic: ", rig.odometry_topic, "\n");
}

absl::Status WriteRigCalibration(const std::string& path, const RigCalibration& rig) {
  std::ofstream file(path);
  if (!file) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  file << RigCalibrationToYaml(rig);
  return file ? absl::OkStatus() : absl::DataLossError(absl::StrCat("write failed: ", path));
}

}  // namespace orchard::geometry
