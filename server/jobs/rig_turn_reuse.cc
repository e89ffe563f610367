#include "server/jobs/rig_turn_reuse.h"

#include <algorithm>
#include <cmath>

#include "Eigen/Geometry"
#include "common/base/status_macros.h"

namespace orchard::jobs {

nlohmann::json RigTurnJson(const RigTurnRecord& r) {
  const Eigen::Vector3d t = r.stated_body_from_camera.translation();
  const Eigen::Quaterniond q(r.stated_body_from_camera.linear());
  return {
      {"stated_body_from_camera",
       {{"translation_m", {t.x(), t.y(), t.z()}}, {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}}},
      {"camera_turn_deg", {r.turn_deg.x(), r.turn_deg.y(), r.turn_deg.z()}},
      {"camera_shift_m", {r.shift_m.x(), r.shift_m.y(), r.shift_m.z()}},
      {"camera_time_offset_s", r.time_offset_s},
      {"turn_from", r.turn_from},
      {"check", r.check}};
}

std::optional<RigTurnRecord> ParseRigTurn(const nlohmann::json& job_result) {
  if (!job_result.is_object() || !job_result.contains("rig_extrinsic")) return std::nullopt;
  const nlohmann::json& j = job_result["rig_extrinsic"];
  try {
    const nlohmann::json& s = j.at("stated_body_from_camera");
    const std::vector<double> t = s.at("translation_m").get<std::vector<double>>();
    const std::vector<double> q = s.at("rotation_wxyz").get<std::vector<double>>();
    const std::vector<double> turn = j.at("camera_turn_deg").get<std::vector<double>>();
    if (t.size() != 3 || q.size() != 4 || turn.size() != 3) return std::nullopt;
    RigTurnRecord r;
    r.stated_body_from_camera = geometry::Pose::Identity();
    r.stated_body_from_camera.linear() =
        Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    r.stated_body_from_camera.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    r.turn_deg = Eigen::Vector3d(turn[0], turn[1], turn[2]);
    if (j.contains("camera_shift_m")) {  // absent in the records of the first version
      const std::vector<double> shift = j["camera_shift_m"].get<std::vector<double>>();
      if (shift.size() != 3) return std::nullopt;
      r.shift_m = Eigen::Vector3d(shift[0], shift[1], shift[2]);
      if (!r.shift_m.allFinite() || r.shift_m.cwiseAbs().maxCoeff() > 0.2) return std::nullopt;
    }
    if (j.contains("camera_time_offset_s")) {
      r.time_offset_s = j["camera_time_offset_s"].get<double>();
      if (!(std::abs(r.time_offset_s) <= 1.0)) return std::nullopt;
    }
    r.turn_from = j.at("turn_from").get<std::string>();
    r.check = j.at("check").get<std::string>();
    if (!r.turn_deg.allFinite() || r.turn_deg.cwiseAbs().maxCoeff() > 5.0) return std::nullopt;
    return r;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

CameraMove MoveOf(const RigTurnRecord& r) {
  CameraMove m;
  m << r.turn_deg, r.shift_m, r.time_offset_s;
  return m;
}

std::string CheckVerdict(const std::optional<fusion::ExtrinsicCheckResult>& check) {
  if (!check) return "off";
  if (!check->checked) return "not judged";
  return check->inconsistent ? "inconsistent" : "consistent";
}

absl::StatusOr<std::vector<RigTurnDonor>> FindRigTurnDonors(store::Store& store, int64_t orchard_id,
                                                            int64_t exclude_job, int page_size) {
  store::JobFilter filter;
  filter.orchard_id = orchard_id;
  filter.state = store::JobState::kSucceeded;
  std::vector<std::pair<int64_t, RigTurnDonor>> found;  // (end time, donor)
  store::PageSpec page;
  page.limit = page_size;
  for (;;) {
    ORCHARD_ASSIGN_OR_RETURN(std::vector<store::JobRecord> jobs, store.ListJobs(filter, page));
    for (const store::JobRecord& job : jobs) {
      if (job.kind != store::JobKind::kLocalize || job.id == exclude_job || !job.session_id) {
        continue;
      }
      const nlohmann::json result = nlohmann::json::parse(job.result_json, nullptr, false);
      std::optional<RigTurnRecord> r = ParseRigTurn(result);
      if (!r || r->check != "consistent") continue;
      found.push_back({job.end_time_ms, RigTurnDonor{job.id, *job.session_id, std::move(*r)}});
    }
    if (static_cast<int>(jobs.size()) < page.limit) break;
    page.after_id = jobs.back().id;
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second.job_id > b.second.job_id;
  });
  std::vector<RigTurnDonor> donors;
  for (auto& [end, donor] : found) donors.push_back(std::move(donor));
  return donors;
}

bool SameStatedExtrinsic(const geometry::Pose& a, const geometry::Pose& b) {
  const double moved = (a.translation() - b.translation()).norm();
  const double turned = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return moved <= 1e-3 && turned <= 0.01 * M_PI / 180.0;
}

const RigTurnDonor* MatchingDonor(const std::vector<RigTurnDonor>& donors,
                                  const geometry::Pose& stated) {
  for (const RigTurnDonor& d : donors) {
    if (SameStatedExtrinsic(d.record.stated_body_from_camera, stated)) return &d;
  }
  return nullptr;
}

}  // namespace orchard::jobs
