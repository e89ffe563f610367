// Copyright 2024 Orchard4D authors.

#include "server/bag/calibration_messages.h"

#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace orchard::bag {
namespace {

std::string FrameName(const std::string& frame) {
  return !frame.empty() && frame.front() == '/' ? frame.substr(1) : frame;
}

}  // namespace

absl::StatusOr<geometry::CameraModel> CameraModelFromInfo(const sensor_msgs::CameraInfo& info) {
  const std::string& model = info.distortion_model;
  const std::string d_text = absl::StrCat("D = [", absl::StrJoin(info.D, ", "), "]");
  const bool plumb_bob = model == "plumb_bob";
  const bool rational = model == "rational_polynomial";
  if (!plumb_bob && !rational && !model.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("distortion model '", model,
                     "' is not supported (only plumb_bob: k1, k2, "
                     "p1, p2); give the intrinsics in a calibration profile"));
  }
  if (model.empty() && !info.D.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("CameraInfo has ", d_text, " but no distortion model"));
  }
  if (!info.D.empty() && info.D.size() < 4) {
    return absl::InvalidArgumentError(
        absl::StrCat(model, " distortion needs at least 4 coefficients, got ", d_text));
  }
  for (size_t i = 4; i < info.D.size(); ++i) {
    if (info.D[i] != 0.0) {
      return absl::InvalidArgumentError(absl::StrCat(
          model, " distortion with ", i == 4 ? "k3" : "higher-order terms", " != 0 (", d_text,
          ") is not supported (only k1, k2, p1, p2); give the intrinsics "
          "in a calibration profile"));
    }
  }
  if (info.binning_x > 1 || info.binning_y > 1 || info.roi.width != 0 || info.roi.height != 0) {
    return absl::InvalidArgumentError(absl::StrCat("CameraInfo with binning ", info.binning_x, "x",
                                                   info.binning_y,
                                                   " or a region of interest is not supported"));
  }
  geometry::CameraModel camera;
  camera.width = static_cast<int>(info.width);
  camera.height = static_cast<int>(info.height);
  camera.fx = info.K[0];
  camera.fy = info.K[4];
  camera.cx = info.K[2];
  camera.cy = info.K[5];
  if (info.K[1] != 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("CameraInfo K has a skew of ", info.K[1], "; not supported"));
  }
  if (info.D.size() >= 4) {
    camera.k1 = info.D[0];
    camera.k2 = info.D[1];
    camera.p1 = info.D[2];
    camera.p2 = info.D[3];
  }
  if (absl::Status valid = camera.Validate(); !valid.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("CameraInfo is not a usable calibration: ", valid.message()));
  }
  return camera;
}

absl::StatusOr<std::vector<StaticTransform>> StaticTransformsFromTf(
    const tf2_msgs::TFMessage& message) {
  std::vector<StaticTransform> out;
  out.reserve(message.transforms.size());
  for (const geometry_msgs::TransformStamped& stamped : message.transforms) {
    StaticTransform transform;
    transform.parent = FrameName(stamped.header.frame_id);
    transform.child = FrameName(stamped.child_frame_id);
    if (transform.parent.empty() || transform.child.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("transform '", stamped.header.frame_id,
                                                     "' -> '", stamped.child_frame_id,
                                                     "' has an empty frame name"));
    }
    const auto& r = stamped.transform.rotation;
    const auto& t = stamped.transform.translation;
    const Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
    const double norm = q.norm();
    if (!std::isfinite(norm) || norm < 1e-6 || !std::isfinite(t.x) || !std::isfinite(t.y) ||
        !std::isfinite(t.z)) {
      return absl::InvalidArgumentError(
          absl::StrCat("transform ", transform.parent, " -> ", transform.child,
                       " has a non-finite translation or a zero / non-finite rotation quaternion"));
    }
    transform.parent_from_child =
        geometry::MakePose(Eigen::Vector3d(t.x, t.y, t.z), q.normalized());
    out.push_back(std::move(transform));
  }
  return out;
}

}  // namespace orchard::bag
