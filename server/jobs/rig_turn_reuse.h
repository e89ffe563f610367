#pragma once

// The camera turn a localize job used, as stored in its result ("rig_extrinsic"), and the
// orchard's earlier jobs whose extrinsic check confirmed theirs: the rig of an orchard is the
// same from visit to visit, so a later session can start from the turn an earlier one found.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "fusion/extrinsic_check.h"
#include "geometry/pose.h"
#include "nlohmann/json.hpp"
#include "server/store/store.h"

namespace orchard::jobs {

struct RigTurnRecord {
  geometry::Pose stated_body_from_camera = geometry::Pose::Identity();
  Eigen::Vector3d turn_deg = Eigen::Vector3d::Zero();  // rig.camera_turn_{x,y,z}_deg
  Eigen::Vector3d shift_m = Eigen::Vector3d::Zero();   // rig.camera_shift_{x,y,z}_m
  double time_offset_s = 0.0;                          // rig.camera_time_offset_s
  std::string turn_from = "none";  // "none", "parameters", "extrinsic check", "job J<id>"
  std::string check = "off";       // the last pass's check: consistent / inconsistent / ...
};

// A camera turn, shift and time offset as one vector: (turn x, y, z in degrees, shift x, y, z
// in metres, time offset in seconds).
using CameraMove = Eigen::Matrix<double, 7, 1>;
CameraMove MoveOf(const RigTurnRecord& r);

// A confirmed turn of an earlier job.
struct RigTurnDonor {
  int64_t job_id = 0;
  int64_t session_id = 0;
  RigTurnRecord record;
};

nlohmann::json RigTurnJson(const RigTurnRecord& r);
std::optional<RigTurnRecord> ParseRigTurn(const nlohmann::json& job_result);

// "consistent", "inconsistent", "not judged" (too few masks) or "off".
std::string CheckVerdict(const std::optional<fusion::ExtrinsicCheckResult>& check);

// The orchard's succeeded localize jobs (other than `exclude_job`) whose last check was
// consistent, the latest first.
absl::StatusOr<std::vector<RigTurnDonor>> FindRigTurnDonors(store::Store& store, int64_t orchard_id,
                                                            int64_t exclude_job,
                                                            int page_size = 500);

// Within 1 mm and 0.01 deg: the same calibration.
bool SameStatedExtrinsic(const geometry::Pose& a, const geometry::Pose& b);

// The latest donor whose stated extrinsic is `stated`, if any.
const RigTurnDonor* MatchingDonor(const std::vector<RigTurnDonor>& donors,
                                  const geometry::Pose& stated);

}  // namespace orchard::jobs
