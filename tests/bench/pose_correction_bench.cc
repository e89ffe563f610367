// Copyright 2024 Orchard4D authors.
//
// LiDAR pose correction on a session bag: streams the bag, runs fusion::PoseCorrector on every
// scan (odometry from /Odometry), prints the registration time per scan, the correction
// map_from_odom over time, and a consistency check: trunks detected (trees::DetectTrunks) in a
// 5 cm map of the first pass and in one of the return pass (split where the odometry yaw has
// turned by 90 degrees from the start), with the raw odometry and with the correction. The
// pass-to-pass disagreement of the same trunk shows the drift; with --truth it also scores
// each pass against the simulator's trees (the odom frame of ground_truth.json's
// world_from_odom: the drift starts at zero there, as the correction does).
//
//   pose_correction_bench --bag B [--bag B2] [--truth ground_truth.json --session K]
//                         [--opt name=value ...] [--disable] [--print-every S]  # --opt over
//                         # the localizer's pose_correction defaults
//                         [--per-trunk]   # each corrected pass-to-pass pair
//                         [--sim SCENARIO --sim-seed N [--sim-set k=v ...]]
//                         [--lidar-odometry [--no-gyro]] [--lo-opt name=value ...]  # the raw
//                         # poses from fusion::LidarOdometry (its registration's options; the
//                         # bag's IMU as its gyro unless --no-gyro), not /Odometry
//
// With --sim (the scenario, seed and --set knobs the bag was simulated with) it rebuilds the
// walk and scores the poses against it: the error of the raw and of the corrected pose of the
// body at every scan (in the world frame: x along the rows, y across them), summarised and in
// time bins of --print-every.

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fusion/lidar_odometry.h"
#include "fusion/point_window.h"
#include "fusion/pose_corrector.h"
#include "fusion/trajectory.h"
#include "fusion/voxel_map.h"
#include "geometry/pose.h"
#include "localize/localize_options.h"
#include "server/bag/frame_source.h"
#include "tests/bench/truth_trees.h"
#include "tests/sim/knobs.h"
#include "tests/sim/scenario.h"
#include "tests/sim/trajectory.h"
#include "trees/trunk_detection.h"

namespace {

using orchard::fusion::PoseCorrector;
using orchard::fusion::PoseCorrectorOptions;
using orchard::geometry::Pose;

constexpr double kMapRangeM = 6.0;   // as the localizer's map (pipeline.map_max_range_m)
constexpr double kMapVoxelM = 0.05;  // pipeline.map_voxel_m
constexpr double kPi = 3.14159265358979323846;

double Yaw(const Pose& pose) {
  const Eigen::Vector3d x = pose.linear().col(0);
  return std::atan2(x.y(), x.x());
}

using orchard::geometry::WrapAngle;

class CorrectionSink : public orchard::bag::SensorSink {
 public:
  // `lidar_odometry`: the poses come from fusion::LidarOdometry on the scans, not /Odometry.
  CorrectionSink(PoseCorrectorOptions options,
                 std::optional<orchard::fusion::LidarOdometryOptions> lidar_odometry)
      : corrector_(options),
        lidar_odometry_(lidar_odometry.value_or(orchard::fusion::LidarOdometryOptions())),
        use_lidar_odometry_(lidar_odometry.has_value()),
        maps_{orchard::fusion::VoxelMap({kMapVoxelM}), orchard::fusion::VoxelMap({kMapVoxelM}),
              orchard::fusion::VoxelMap({kMapVoxelM}), orchard::fusion::VoxelMap({kMapVoxelM})} {}

  absl::Status OnCameraModel(const orchard::geometry::CameraModel&, double) override {
    return absl::OkStatus();
  }
  absl::Status OnStaticTransform(const std::string& parent, const std::string& child,
                                 const Pose& parent_from_child) override {
    if (parent == "body" && child == "os_sensor") body_from_lidar_ = parent_from_child;
    return absl::OkStatus();
  }
  absl::Status OnPose(const orchard::fusion::PoseSample& pose) override {
    return use_lidar_odometry_ ? absl::OkStatus() : AddPose(pose);
  }
  absl::Status OnScan(orchard::fusion::LidarScan scan) override {
    if (use_lidar_odometry_ && !scan.points.empty()) {
      absl::StatusOr<std::vector<orchard::fusion::PoseSample>> poses =
          lidar_odometry_.AddScan(scan, body_from_lidar_);
      if (!poses.ok()) return poses.status();
      pending_.push_back(std::move(scan));
      for (const orchard::fusion::PoseSample& p : *poses) {
        if (absl::Status s = AddPose(p); !s.ok()) return s;
      }
      return absl::OkStatus();
    }
    pending_.push_back(std::move(scan));
    return Advance(false);
  }
  absl::Status OnFrame(orchard::fusion::CameraFrame) override { return absl::OkStatus(); }
  // The simulator's IMU is the LiDAR's (os_imu = os_sensor).
  absl::Status OnImu(const orchard::bag::ImuSample& imu) override {
    if (!use_lidar_odometry_ || !use_gyro_) return absl::OkStatus();
    absl::StatusOr<std::vector<orchard::fusion::PoseSample>> poses =
        lidar_odometry_.AddGyro(imu.stamp_s, body_from_lidar_.linear() * imu.angular_velocity);
    if (!poses.ok()) return poses.status();
    for (const orchard::fusion::PoseSample& p : *poses) {
      if (absl::Status s = AddPose(p); !s.ok()) return s;
    }
    return absl::OkStatus();
  }
  void set_use_gyro(bool use) { use_gyro_ = use; }

  absl::Status Finish() {
    if (use_lidar_odometry_) {
      absl::StatusOr<std::vector<orchard::fusion::PoseSample>> rest = lidar_odometry_.Finish();
      if (!rest.ok()) return rest.status();
      for (const orchard::fusion::PoseSample& p : *rest) {
        if (absl::Status s = AddPose(p); !s.ok()) return s;
      }
    }
    return Advance(true);
  }
  const orchard::fusion::LidarOdometry& lidar_odometry() const { return lidar_odometry_; }

  const PoseCorrector& corrector() const { return corrector_; }
  const std::vector<PoseCorrector::ScanResult>& results() const { return results_; }
  // 0: raw pass 1, 1: raw pass 2, 2: corrected pass 1, 3: corrected pass 2.
  const orchard::fusion::VoxelMap& map(int k) const { return maps_[k]; }
  double turn_time_s() const { return turn_time_s_; }
  const orchard::fusion::Trajectory& odometry() const { return odometry_; }

 private:
  absl::Status AddPose(const orchard::fusion::PoseSample& pose) {
    if (odometry_.empty()) first_yaw_ = Yaw(pose.map_from_body);
    if (absl::Status s = odometry_.Add(pose); !s.ok()) return s;
    return Advance(false);
  }

  absl::Status Advance(bool flush) {
    while (!pending_.empty()) {
      orchard::fusion::LidarScan& scan = pending_.front();
      const absl::StatusOr<PoseCorrector::ScanResult> result =
          corrector_.AddScan(scan, odometry_, body_from_lidar_);
      if (absl::IsUnavailable(result.status())) {
        if (!flush) break;
      } else if (absl::IsOutOfRange(result.status())) {
        // before the first pose
      } else if (!result.ok()) {
        return result.status();
      } else {
        results_.push_back(*result);
        AddToMaps(scan, result->stamp_s);
      }
      pending_.erase(pending_.begin());
    }
    return absl::OkStatus();
  }

  // The scan deskewed with the raw odometry, within kMapRangeM of the sensor, into the raw map
  // of its pass, and moved by the correction at its mid time into the corrected one.
  void AddToMaps(const orchard::fusion::LidarScan& scan, double mid_s) {
    const absl::StatusOr<orchard::fusion::PointCloudView> added =
        window_.AddScan(scan, odometry_, body_from_lidar_);
    if (!added.ok()) return;
    const Pose odom = odometry_.AtClamped(mid_s);
    const bool returning = std::abs(WrapAngle(Yaw(odom) - first_yaw_)) > kPi / 2;
    if (returning && turn_time_s_ == 0.0) turn_time_s_ = mid_s;
    const Eigen::Vector3f c = odom.translation().cast<float>();
    const Eigen::Isometry3f correction = corrector_.MapFromOdom(mid_s).cast<float>();
    const float r2 = static_cast<float>(kMapRangeM * kMapRangeM);
    std::vector<Eigen::Vector3f> raw, corrected;
    for (size_t i = 0; i < added->size; ++i) {
      const Eigen::Vector3f p(added->x[i], added->y[i], added->z[i]);
      if ((p - c).squaredNorm() > r2) continue;
      raw.push_back(p);
      corrected.push_back(correction * p);
    }
    maps_[returning ? 1 : 0].Add(raw);
    maps_[returning ? 3 : 2].Add(corrected);
    window_.DropBefore(scan.stamp_s);
  }

  PoseCorrector corrector_;
  orchard::fusion::LidarOdometry lidar_odometry_;
  bool use_lidar_odometry_ = false;
  bool use_gyro_ = true;
  Pose body_from_lidar_ = Pose::Identity();
  orchard::fusion::Trajectory odometry_;
  orchard::fusion::PointWindow window_;
  orchard::fusion::VoxelMap maps_[4];
  std::vector<orchard::fusion::LidarScan> pending_;
  std::vector<PoseCorrector::ScanResult> results_;
  double first_yaw_ = 0.0;
  double turn_time_s_ = 0.0;
};

bool SetOption(PoseCorrectorOptions* o, const std::string& name, double v) {
  std::map<std::string, double*> doubles = {
      {"min_range_m", &o->min_range_m},
      {"max_range_m", &o->max_range_m},
      {"scan_voxel_m", &o->scan_voxel_m},
      {"map_voxel_m", &o->map_voxel_m},
      {"shape_ratio", &o->shape_ratio},
      {"max_ground_share", &o->max_ground_share},
      {"ground_band_m", &o->ground_band_m},
      {"min_std_m", &o->min_std_m},
      {"max_correspondence_m", &o->max_correspondence_m},
      {"kernel_sigma", &o->kernel_sigma},
      {"max_step_translation_m", &o->max_step_translation_m},
      {"max_step_rotation_rad", &o->max_step_rotation_rad},
      {"map_keep_radius_m", &o->map_keep_radius_m},
      {"deskew_step_s", &o->deskew_step_s},
      {"prior_translation_m", &o->prior_translation_m},
      {"prior_rotation_rad", &o->prior_rotation_rad},
      {"turn_prior_rotation_rad", &o->turn_prior_rotation_rad},
      {"trunks.max_range_m", &o->trunks.max_range_m},
      {"trunks.min_sigma_m", &o->trunks.min_sigma_m},
      {"trunks.association_gate_m", &o->trunks.association_gate_m},
      {"trunks.max_rms_m", &o->trunks.max_rms_m},
  };
  if (name == "trunks.enabled") {
    o->trunks.enabled = v != 0.0;
    return true;
  }
  std::map<std::string, int*> ints = {{"max_registration_points", &o->max_registration_points},
                                      {"min_voxel_points", &o->min_voxel_points},
                                      {"max_iterations", &o->max_iterations},
                                      {"min_correspondences", &o->min_correspondences},
                                      {"model", &o->model}};
  if (auto it = doubles.find(name); it != doubles.end()) {
    *it->second = v;
  } else if (auto jt = ints.find(name); jt != ints.end()) {
    *jt->second = static_cast<int>(v);
  } else {
    return false;
  }
  return true;
}

std::vector<Eigen::Vector2d> Trunks(const orchard::fusion::VoxelMap& map) {
  std::vector<Eigen::Vector2d> out;
  const absl::StatusOr<orchard::trees::TrunkDetection> detection =
      orchard::trees::DetectTrunks(map.Points());
  if (!detection.ok()) return out;
  for (const auto& t : detection->trunks) out.push_back(t.position.head<2>());
  for (const auto& t : detection->posts) out.push_back(t.position.head<2>());
  return out;
}

struct Agreement {
  int matched = 0;
  double mean = 0.0;
  double max = 0.0;
  Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();  // b - a
};

// Each trunk of `a` with its nearest in `b` (within 0.3 m); `print`: one line per pair.
Agreement Compare(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                  bool print = false) {
  Agreement out;
  for (const Eigen::Vector2d& p : a) {
    double best = 0.3;
    const Eigen::Vector2d* match = nullptr;
    for (const Eigen::Vector2d& q : b) {
      if ((q - p).norm() < best) best = (q - p).norm(), match = &q;
    }
    if (match == nullptr) continue;
    if (print) {
      std::printf("    (%+8.3f %+8.3f) -> (%+.3f %+.3f) %.3f m\n", p.x(), p.y(), match->x() - p.x(),
                  match->y() - p.y(), best);
    }
    ++out.matched;
    out.mean += best;
    out.max = std::max(out.max, best);
    out.mean_offset += *match - p;
  }
  if (out.matched > 0) {
    out.mean /= out.matched;
    out.mean_offset /= out.matched;
  }
  return out;
}

void PrintAgreement(const char* what, const Agreement& a, size_t na, size_t nb) {
  std::printf("  %-34s %2d matched (of %zu, %zu)  mean %.4f m  max %.4f m  offset (%+.4f %+.4f)\n",
              what, a.matched, na, nb, a.mean, a.max, a.mean_offset.x(), a.mean_offset.y());
}

struct SimWalk {
  std::string scenario;
  uint64_t seed = 1;
  std::vector<std::string> sets;
};

// Error of the raw and the corrected body pose against the simulated walk, per scan.
int ScoreAgainstWalk(const SimWalk& walk, int session, double print_every_s,
                     const std::vector<PoseCorrector::ScanResult>& results,
                     const orchard::fusion::Trajectory& odometry) {
  absl::StatusOr<orchard::sim::SimKnobs> knobs = orchard::sim::ScenarioKnobs(walk.scenario);
  if (!knobs.ok()) {
    std::fprintf(stderr, "%s\n", std::string(knobs.status().message()).c_str());
    return 2;
  }
  for (const std::string& set : walk.sets) {
    if (absl::Status s = orchard::sim::SetKnob(*knobs, set); !s.ok()) {
      std::fprintf(stderr, "%s\n", std::string(s.message()).c_str());
      return 2;
    }
  }
  const std::vector<std::string> dates =
      orchard::sim::SessionDates(static_cast<int>(knobs->sessions));
  if (session < 0 || session >= static_cast<int>(dates.size())) {
    std::fprintf(stderr, "--session %d: the scenario has %zu sessions\n", session, dates.size());
    return 2;
  }
  // As the simulator: the bag's clock starts at 14:00 UTC of the date plus 10 min per session,
  // and the odometry frame is the gravity-aligned body frame at the start.
  const orchard::sim::Trajectory trajectory(*knobs, session, walk.seed);
  const double t0 =
      static_cast<double>(orchard::sim::EpochSeconds(dates[session])) + 14 * 3600 + 600 * session;
  const Pose world_from_odom = orchard::geometry::GravityAligned(trajectory.WorldFromBody(0.0));
  struct Error {
    double t, x, y, raw_x, raw_y, raw_h, cor_x, cor_y, cor_h, raw_yaw, cor_yaw;
  };
  std::vector<Error> errors;
  for (const PoseCorrector::ScanResult& r : results) {
    const double t = r.stamp_s - t0;
    if (t < 0.0 || t > trajectory.duration_s()) continue;
    const Pose truth = trajectory.WorldFromBody(t);
    const Pose raw = world_from_odom * odometry.AtClamped(r.stamp_s);
    const Pose corrected = world_from_odom * r.map_from_odom * odometry.AtClamped(r.stamp_s);
    const Eigen::Vector3d er = raw.translation() - truth.translation();
    const Eigen::Vector3d ec = corrected.translation() - truth.translation();
    errors.push_back(
        {t, truth.translation().x(), truth.translation().y(), er.x(), er.y(), er.head<2>().norm(),
         ec.x(), ec.y(), ec.head<2>().norm(),
         WrapAngle(orchard::geometry::YawOf(raw) - orchard::geometry::YawOf(truth)),
         WrapAngle(orchard::geometry::YawOf(corrected) - orchard::geometry::YawOf(truth))});
  }
  if (errors.empty()) {
    std::fprintf(stderr, "no scan falls in the simulated walk (wrong --sim or --session?)\n");
    return 1;
  }
  auto summary = [&](const char* what, double Error::*h, double Error::*x, double Error::*y) {
    std::vector<double> v;
    double sq = 0.0, sq_x = 0.0, sq_y = 0.0;
    for (const Error& e : errors) {
      v.push_back(e.*h);
      sq += e.*h * e.*h;
      sq_x += e.*x * e.*x;
      sq_y += e.*y * e.*y;
    }
    std::sort(v.begin(), v.end());
    const double n = static_cast<double>(v.size());
    std::printf(
        "  %-10s horizontal error: rms %.4f m  median %.4f  p95 %.4f  max %.4f   rms along "
        "rows (x) %.4f, across (y) %.4f\n",
        what, std::sqrt(sq / n), v[v.size() / 2], v[v.size() * 95 / 100], v.back(),
        std::sqrt(sq_x / n), std::sqrt(sq_y / n));
  };
  std::printf("pose error against the simulated walk (%zu scans, world frame):\n", errors.size());
  summary("raw", &Error::raw_h, &Error::raw_x, &Error::raw_y);
  summary("corrected", &Error::cor_h, &Error::cor_x, &Error::cor_y);
  double max_raw_yaw = 0.0, max_yaw = 0.0;
  for (const Error& e : errors) {
    max_raw_yaw = std::max(max_raw_yaw, std::abs(e.raw_yaw));
    max_yaw = std::max(max_yaw, std::abs(e.cor_yaw));
  }
  std::printf("  yaw error: raw max %.3f deg, corrected max %.3f deg\n", max_raw_yaw * 180 / kPi,
              max_yaw * 180 / kPi);
  std::printf(
      "  t s     walk x, y m        raw error x, y m     corrected x, y m   yaw deg raw, "
      "corrected\n");
  double next = -1e9;
  for (const Error& e : errors) {
    if (e.t < next && &e != &errors.back()) continue;
    next = e.t + print_every_s;
    std::printf("  %6.1f  (%+7.2f %+6.2f)  (%+.3f %+.3f)  (%+.3f %+.3f)  %+.3f %+.3f\n", e.t, e.x,
                e.y, e.raw_x, e.raw_y, e.cor_x, e.cor_y, e.raw_yaw * 180 / kPi,
                e.cor_yaw * 180 / kPi);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> bags;
  std::string truth_path;
  int session = 0;
  double print_every_s = 2.0;
  bool per_trunk = false;
  SimWalk walk;
  // The localizer's settings (its odometry prior), so that the bench shows what a job does.
  PoseCorrectorOptions options = orchard::localize::LocalizeOptions().pose_correction;
  std::optional<orchard::fusion::LidarOdometryOptions> lidar_odometry;
  bool no_gyro = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--bag" && has_value) {
      bags.emplace_back(argv[++i]);
    } else if (a == "--truth" && has_value) {
      truth_path = argv[++i];
    } else if (a == "--session" && has_value) {
      session = std::atoi(argv[++i]);
    } else if (a == "--print-every" && has_value) {
      print_every_s = std::atof(argv[++i]);
    } else if (a == "--sim" && has_value) {
      walk.scenario = argv[++i];
    } else if (a == "--sim-seed" && has_value) {
      walk.seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--sim-set" && has_value) {
      walk.sets.emplace_back(argv[++i]);
    } else if (a == "--per-trunk") {
      per_trunk = true;
    } else if (a == "--lidar-odometry") {
      if (!lidar_odometry) lidar_odometry = orchard::fusion::LidarOdometryOptions();
    } else if (a == "--lo-opt" && has_value) {
      if (!lidar_odometry) lidar_odometry = orchard::fusion::LidarOdometryOptions();
      const std::string kv = argv[++i];
      const size_t eq = kv.find('=');
      if (eq == std::string::npos || !SetOption(&lidar_odometry->registration, kv.substr(0, eq),
                                                std::atof(kv.c_str() + eq + 1))) {
        std::fprintf(stderr, "unknown option %s\n", kv.c_str());
        return 2;
      }
    } else if (a == "--no-gyro") {
      no_gyro = true;
    } else if (a == "--disable") {
      options.enabled = false;
    } else if (a == "--opt" && has_value) {
      const std::string kv = argv[++i];
      const size_t eq = kv.find('=');
      if (eq == std::string::npos ||
          !SetOption(&options, kv.substr(0, eq), std::atof(kv.c_str() + eq + 1))) {
        std::fprintf(stderr, "unknown option %s\n", kv.c_str());
        return 2;
      }
    } else {
      std::fprintf(stderr,
                   "usage: %s --bag B [--bag B2] [--truth ground_truth.json --session K] "
                   "[--opt name=value] [--disable] [--print-every S] [--per-trunk] "
                   "[--sim SCENARIO --sim-seed N [--sim-set k=v]]\n",
                   argv[0]);
      return 2;
    }
  }
  if (bags.empty()) {
    std::fprintf(stderr, "no --bag\n");
    return 2;
  }
  if (absl::Status s = options.Validate(); !s.ok()) {
    std::fprintf(stderr, "error: %s\n", std::string(s.message()).c_str());
    return 2;
  }

  CorrectionSink sink(options, lidar_odometry);
  sink.set_use_gyro(!no_gyro);
  orchard::bag::StreamStats stats;
  const auto start = std::chrono::steady_clock::now();
  absl::Status status = orchard::bag::StreamSession(bags, orchard::bag::SensorProfile(),
                                                    orchard::bag::StreamOptions(), sink, &stats);
  if (status.ok()) status = sink.Finish();
  if (!status.ok()) {
    std::fprintf(stderr, "error: %s\n", std::string(status.message()).c_str());
    return 1;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const auto& results = sink.results();
  std::vector<double> ms;
  for (const auto& r : results) ms.push_back(r.ms);
  std::sort(ms.begin(), ms.end());
  const PoseCorrector::Stats& cs = sink.corrector().stats();
  std::printf("streamed %llu scans, %llu points, %llu poses in %.1f s\n",
              static_cast<unsigned long long>(stats.scans),
              static_cast<unsigned long long>(stats.points),
              static_cast<unsigned long long>(stats.poses), wall_s);
  if (!ms.empty()) {
    std::printf(
        "corrector: %lld scans, mean %.2f ms/scan, median %.2f, p95 %.2f, max %.2f "
        "(one core)\n",
        static_cast<long long>(cs.scans), cs.total_ms / std::max<int64_t>(1, cs.scans),
        ms[ms.size() / 2], ms[ms.size() * 95 / 100], ms.back());
  }
  std::printf(
      "registrations %lld, converged %lld, rejected %lld, mean fitness %.3f, mean iterations "
      "%.1f, max step %.4f m, max correction %.4f m / %.3f deg, map voxels %zu\n",
      static_cast<long long>(cs.registrations), static_cast<long long>(cs.registrations_converged),
      static_cast<long long>(cs.registrations_rejected), cs.mean_fitness, cs.mean_iterations,
      cs.max_step_m, cs.max_correction_m, cs.max_correction_yaw_rad * 180 / kPi, cs.map_voxels);
  if (options.trunks.enabled) {
    std::printf("stems: %lld found (%.1f per scan), %lld matched to a landmark, %zu landmarks\n",
                static_cast<long long>(cs.trunk_observations),
                static_cast<double>(cs.trunk_observations) / std::max<int64_t>(1, cs.scans),
                static_cast<long long>(cs.trunk_matches), cs.trunk_landmarks);
  }

  if (lidar_odometry) {
    const orchard::fusion::LidarOdometry::Stats ls = sink.lidar_odometry().stats();
    std::printf(
        "lidar odometry (the raw poses): %lld scans (%lld turned with the gyro), %.1f m, %.2f "
        "ms/scan, %lld registrations rejected, levelled on %d ground points (roll %.2f pitch "
        "%.2f deg)\n",
        static_cast<long long>(ls.scans), static_cast<long long>(ls.scans_with_gyro), ls.distance_m,
        ls.registration.total_ms / std::max<int64_t>(1, ls.scans),
        static_cast<long long>(ls.registration.registrations_rejected), ls.ground_inliers,
        ls.level_roll_rad * 180 / kPi, ls.level_pitch_rad * 180 / kPi);
  }
  std::printf("corrections map_from_odom (t from the first scan):\n");
  double next_print = -1e9;
  const double t0 = results.empty() ? 0.0 : results.front().stamp_s;
  for (const auto& r : results) {
    if (r.stamp_s < next_print && &r != &results.back()) continue;
    next_print = r.stamp_s + print_every_s;
    const Eigen::Vector3d t = r.map_from_odom.translation();
    std::printf("  t %6.1f s  (%+.4f %+.4f %+.4f) m  yaw %+.3f deg  corr %4d/%4d it %2d%s\n",
                r.stamp_s - t0, t.x(), t.y(), t.z(), Yaw(r.map_from_odom) * 180 / kPi,
                r.correspondences, r.points, r.iterations, r.rejected ? " REJECTED" : "");
  }
  std::printf("turn (yaw 90 deg from the start) at t %.1f s\n", sink.turn_time_s() - t0);

  const std::vector<Eigen::Vector2d> raw1 = Trunks(sink.map(0));
  const std::vector<Eigen::Vector2d> raw2 = Trunks(sink.map(1));
  const std::vector<Eigen::Vector2d> cor1 = Trunks(sink.map(2));
  const std::vector<Eigen::Vector2d> cor2 = Trunks(sink.map(3));
  std::printf("pass-to-pass trunk/post disagreement (return minus first pass):\n");
  PrintAgreement("raw odometry", Compare(raw1, raw2), raw1.size(), raw2.size());
  PrintAgreement("corrected", Compare(cor1, cor2, per_trunk), cor1.size(), cor2.size());

  if (!walk.scenario.empty()) {
    if (const int rc = ScoreAgainstWalk(walk, session, print_every_s, results, sink.odometry());
        rc != 0) {
      return rc;
    }
  }
  if (truth_path.empty()) return 0;
  absl::StatusOr<std::vector<orchard::metrics::TruthTree>> truth_trees =
      orchard::bench::TruthTreesInOdom(truth_path, session);
  if (!truth_trees.ok()) {
    std::fprintf(stderr, "%s\n", std::string(truth_trees.status().message()).c_str());
    return 1;
  }
  std::vector<Eigen::Vector2d> trees;
  for (const orchard::metrics::TruthTree& t : *truth_trees) trees.push_back(t.position.head<2>());
  std::printf("trunks against the true trees (detected minus truth; posts are not trees):\n");
  auto score = [&](const char* what, const std::vector<Eigen::Vector2d>& detected, bool print) {
    // Nearest true tree within 0.3 m: posts stand 0.5 m from trees, so they do not match.
    PrintAgreement(what, Compare(trees, detected, print), trees.size(), detected.size());
  };
  score("raw odometry, first pass", raw1, false);
  score("raw odometry, return pass", raw2, false);
  score("corrected, first pass", cor1, per_trunk);
  score("corrected, return pass", cor2, per_trunk);
  return 0;
}
