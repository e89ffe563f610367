// Copyright 2024 Orchard4D authors.
//
// Trunk detection on a real session map: streams one session's bags into a trajectory, a LiDAR
// point window and a voxel map the way common/localize/localizer.cc does (range crop 8 m for the
// window, 6 m around the sensor for the 5 cm map, every 4th scan in the map), runs
// trees::DetectTrunks and prints trunks, posts and the rejected clusters. With the simulator's
// ground truth it scores the detection: per true tree the nearest trunk and its distance, the false
// detections, and whether trees::LayoutFromTrunks names the trunks like the simulator.
//
//   trunk_debug --bag B [--bag B2...] [--cache MAP.bin] [--ply MAP.ply]
//               [--truth ground_truth.json --session K] [--opt name=value ...] [--verbose]
//               [--map-every N]   # every Nth scan into the map (default 4, as the pipeline)
//   trunk_debug --cache MAP.bin ...   # an existing cache: no bag needed
//
// --cache: when the file exists the map is read from it (no streaming), otherwise it is written
// after streaming. --opt sets a TrunkOptions field (see kOptionFields below).

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "fusion/point_window.h"
#include "fusion/scan_crop.h"
#include "fusion/trajectory.h"
#include "fusion/voxel_map.h"
#include "server/bag/frame_source.h"
#include "trees/tree_layout.h"
#include "trees/trunk_detection.h"

namespace {

using orchard::trees::TrunkOptions;

constexpr double kWindowRangeM = 8.0;  // LocalizeOptions::pipeline.max_point_range_m
constexpr double kMapRangeM = 6.0;     // LocalizeOptions::pipeline.map_max_range_m
constexpr double kMapVoxelM = 0.05;    // LocalizeOptions::pipeline.map_voxel_m

// Poses and scans into the map, as SessionLocalizer::Impl::Advance does (without frames: the
// window is emptied behind each added scan).
class MapSink : public orchard::bag::SensorSink {
 public:
  explicit MapSink(int map_every)
      : map_(orchard::fusion::VoxelMapOptions{kMapVoxelM}), map_every_(map_every) {}

  absl::Status OnCameraModel(const orchard::geometry::CameraModel&, double) override {
    return absl::OkStatus();
  }
  absl::Status OnStaticTransform(const std::string& parent, const std::string& child,
                                 const orchard::geometry::Pose& parent_from_child) override {
    if (parent == "body" && child == "os_sensor") body_from_lidar_ = parent_from_child;
    return absl::OkStatus();
  }
  absl::Status OnPose(const orchard::fusion::PoseSample& pose) override {
    if (trajectory_.empty()) first_pose_xy_ = pose.map_from_body.translation().head<2>();
    if (absl::Status s = trajectory_.Add(pose); !s.ok()) return s;
    return Advance(false);
  }
  absl::Status OnScan(orchard::fusion::LidarScan scan) override {
    orchard::fusion::CropRange(&scan, kWindowRangeM);
    pending_.push_back(std::move(scan));
    return Advance(false);
  }
  absl::Status OnFrame(orchard::fusion::CameraFrame) override { return absl::OkStatus(); }

  absl::Status Finish() { return Advance(true); }
  std::vector<Eigen::Vector3f> Points() const { return map_.Points(); }
  Eigen::Vector2d first_pose_xy() const { return first_pose_xy_; }
  int scans_used() const { return scans_used_; }

 private:
  absl::Status Advance(bool flush) {
    while (!pending_.empty()) {
      orchard::fusion::LidarScan& scan = pending_.front();
      absl::StatusOr<orchard::fusion::PointCloudView> added =
          window_.AddScan(scan, trajectory_, body_from_lidar_);
      if (absl::IsUnavailable(added.status())) {
        if (!flush) break;
      } else if (absl::IsOutOfRange(added.status())) {
        // before the first pose
      } else if (!added.ok()) {
        return added.status();
      } else {
        if (scans_used_++ % map_every_ != 0) {
          window_.DropBefore(scan.stamp_s - 1.0);
          pending_.erase(pending_.begin());
          continue;
        }
        const Eigen::Vector3f c = trajectory_.AtClamped(scan.stamp_s).translation().cast<float>();
        const float r2 = static_cast<float>(kMapRangeM * kMapRangeM);
        std::vector<Eigen::Vector3f> cropped;
        for (size_t i = 0; i < added->size; ++i) {
          const Eigen::Vector3f p(added->x[i], added->y[i], added->z[i]);
          if ((p - c).squaredNorm() <= r2) cropped.push_back(p);
        }
        map_.Add(cropped);
        window_.DropBefore(scan.stamp_s - 1.0);
      }
      pending_.erase(pending_.begin());
    }
    return absl::OkStatus();
  }

  orchard::geometry::Pose body_from_lidar_ = orchard::geometry::Pose::Identity();
  orchard::fusion::Trajectory trajectory_;
  orchard::fusion::PointWindow window_;
  orchard::fusion::VoxelMap map_;
  std::vector<orchard::fusion::LidarScan> pending_;
  int map_every_ = 1;
  Eigen::Vector2d first_pose_xy_ = Eigen::Vector2d::Zero();
  int scans_used_ = 0;
};

// Cache: "TRUNKMAP", first pose x y (2 doubles), count (uint64), then x y z floats.
bool ReadCache(const std::string& path, std::vector<Eigen::Vector3f>* points,
               Eigen::Vector2d* first_xy) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char magic[8];
  uint64_t n = 0;
  double xy[2];
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(xy), sizeof(xy));
  in.read(reinterpret_cast<char*>(&n), sizeof(n));
  if (!in || std::memcmp(magic, "TRUNKMAP", 8) != 0) return false;
  points->resize(n);
  in.read(reinterpret_cast<char*>(points->data()), static_cast<std::streamsize>(n * 12));
  *first_xy = Eigen::Vector2d(xy[0], xy[1]);
  return static_cast<bool>(in);
}

void WriteCache(const std::string& path, const std::vector<Eigen::Vector3f>& points,
                const Eigen::Vector2d& first_xy) {
  std::ofstream out(path, std::ios::binary);
  const double xy[2] = {first_xy.x(), first_xy.y()};
  const uint64_t n = points.size();
  out.write("TRUNKMAP", 8);
  out.write(reinterpret_cast<const char*>(xy), sizeof(xy));
  out.write(reinterpret_cast<const char*>(&n), sizeof(n));
  for (const Eigen::Vector3f& p : points) {
    out.write(reinterpret_cast<const char*>(p.data()), 12);
  }
}

void WritePly(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex " << points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (const Eigen::Vector3f& p : points) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
}

bool SetOption(TrunkOptions* o, const std::string& name, double v) {
  std::map<std::string, double*> doubles = {
      {"ground_cell_m", &o->ground_cell_m},
      {"ground_percentile", &o->ground_percentile},
      {"ground_max_step_m", &o->ground_max_step_m},
      {"slice_min_m", &o->slice_min_m},
      {"slice_max_m", &o->slice_max_m},
      {"cluster_tolerance_m", &o->cluster_tolerance_m},
      {"min_height_fraction", &o->min_height_fraction},
      {"min_radius_m", &o->min_radius_m},
      {"max_radius_m", &o->max_radius_m},
      {"max_extent_m", &o->max_extent_m},
      {"canopy_band_min_m", &o->canopy_band_min_m},
      {"canopy_band_max_m", &o->canopy_band_max_m},
      {"canopy_radius_m", &o->canopy_radius_m},
      {"canopy_inner_radius_m", &o->canopy_inner_radius_m},
      {"post_canopy_ratio", &o->post_canopy_ratio},
      {"lattice_tolerance", &o->lattice_tolerance},
      {"row_gap_m", &o->row_gap_m},
      {"merge_distance_m", &o->merge_distance_m},
  };
  std::map<std::string, int*> ints = {{"ground_min_points", &o->ground_min_points},
                                      {"ground_smooth_cells", &o->ground_smooth_cells},
                                      {"min_cluster_points", &o->min_cluster_points},
                                      {"max_cluster_points", &o->max_cluster_points},
                                      {"min_canopy_points", &o->min_canopy_points}};
  std::map<std::string, bool*> bools = {{"classify_posts", &o->classify_posts},
                                        {"lattice_posts", &o->lattice_posts}};
  if (auto it = doubles.find(name); it != doubles.end()) {
    *it->second = v;
  } else if (auto jt = ints.find(name); jt != ints.end()) {
    *jt->second = static_cast<int>(v);
  } else if (auto kt = bools.find(name); kt != bools.end()) {
    *kt->second = v != 0.0;
  } else {
    return false;
  }
  return true;
}

void PrintTrunk(const char* kind, const orchard::trees::DetectedTrunk& t) {
  std::printf("  %-6s (%7.3f %7.3f %7.3f) r %.3f pts %4d canopy %4d%s\n", kind, t.position.x(),
              t.position.y(), t.position.z(), t.radius_m, t.points, t.canopy_points,
              t.off_lattice ? " off-lattice" : "");
}

struct TruthTree {
  std::string id;
  Eigen::Vector3d odom = Eigen::Vector3d::Zero();
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> bags;
  std::string cache, ply, truth_path;
  int session = 0;
  bool verbose = false;
  int map_every = 4;  // LocalizeOptions::pipeline.map_every_n_scans
  TrunkOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--bag" && has_value) {
      bags.emplace_back(argv[++i]);
    } else if (a == "--cache" && has_value) {
      cache = argv[++i];
    } else if (a == "--ply" && has_value) {
      ply = argv[++i];
    } else if (a == "--truth" && has_value) {
      truth_path = argv[++i];
    } else if (a == "--session" && has_value) {
      session = std::atoi(argv[++i]);
    } else if (a == "--map-every" && has_value) {
      map_every = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--verbose") {
      verbose = true;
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
                   "usage: %s --bag B [--bag B2] [--cache MAP.bin] [--ply MAP.ply] "
                   "[--truth ground_truth.json --session K] [--opt name=value] [--verbose] "
                   "[--map-every N]\n",
                   argv[0]);
      return 2;
    }
  }

  std::vector<Eigen::Vector3f> points;
  Eigen::Vector2d first_xy = Eigen::Vector2d::Zero();
  if (cache.empty() || !ReadCache(cache, &points, &first_xy)) {
    if (bags.empty()) {
      std::fprintf(stderr, "no bag given and no readable --cache\n");
      return 2;
    }
    MapSink sink(map_every);
    orchard::bag::StreamStats stats;
    absl::Status status = orchard::bag::StreamSession(bags, orchard::bag::SensorProfile(),
                                                      orchard::bag::StreamOptions(), sink, &stats);
    if (status.ok()) status = sink.Finish();
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s\n", std::string(status.message()).c_str());
      return 1;
    }
    points = sink.Points();
    first_xy = sink.first_pose_xy();
    std::printf("streamed %llu scans (%d used, every %d in the map), %llu poses\n",
                static_cast<unsigned long long>(stats.scans), sink.scans_used(), map_every,
                static_cast<unsigned long long>(stats.poses));
    if (!cache.empty()) WriteCache(cache, points, first_xy);
  }
  std::printf("map: %zu voxels, first pose (%.3f %.3f)\n", points.size(), first_xy.x(),
              first_xy.y());
  if (!ply.empty()) WritePly(ply, points);

  const absl::StatusOr<orchard::trees::TrunkDetection> detection =
      orchard::trees::DetectTrunks(points, options);
  if (!detection.ok()) {
    std::fprintf(stderr, "error: %s\n", std::string(detection.status().message()).c_str());
    return 1;
  }
  std::printf("ground median %.3f, slice points %d, clusters %d, rejected %d\n",
              detection->ground_z_median, detection->slice_points, detection->clusters,
              detection->rejected_clusters);
  for (const auto& t : detection->trunks) PrintTrunk("trunk", t);
  for (const auto& t : detection->posts) PrintTrunk("post", t);
  if (verbose) {
    for (const auto& r : detection->rejected) {
      std::printf("  rejected (%7.3f %7.3f) pts %4d: %s\n", r.center.x(), r.center.y(), r.points,
                  r.reason.c_str());
    }
  }

  std::vector<Eigen::Vector3d> trunk_positions;
  for (const auto& t : detection->trunks) trunk_positions.push_back(t.position);
  std::vector<orchard::trees::TreeLayoutEntry> layout;
  if (!trunk_positions.empty()) {
    orchard::trees::LayoutOptions lo;
    lo.numbering_origin = first_xy;
    absl::StatusOr<std::vector<orchard::trees::TreeLayoutEntry>> l =
        orchard::trees::LayoutFromTrunks(trunk_positions, lo);
    if (l.ok()) layout = *l;
  }

  if (truth_path.empty()) return 0;
  std::ifstream in(truth_path);
  const nlohmann::json truth = nlohmann::json::parse(in, nullptr, false);
  if (truth.is_discarded() || !truth.contains("sessions") ||
      session >= static_cast<int>(truth["sessions"].size())) {
    std::fprintf(stderr, "cannot read session %d of %s\n", session, truth_path.c_str());
    return 1;
  }
  Eigen::Matrix4d world_from_odom;
  const nlohmann::json& m = truth["sessions"][session]["world_from_odom"];
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) world_from_odom(r, c) = m[r][c].get<double>();
  }
  const Eigen::Matrix4d odom_from_world = world_from_odom.inverse();
  std::vector<TruthTree> trees;
  for (const nlohmann::json& t : truth["trees"]) {
    const Eigen::Vector4d w(t["position"][0].get<double>(), t["position"][1].get<double>(),
                            t["position"][2].get<double>(), 1.0);
    trees.push_back({t["id"].get<std::string>(), (odom_from_world * w).head<3>()});
  }
  // The simulator's trellis posts (tests/sim/orchard_model.cc), world frame, to the odom frame.
  std::vector<Eigen::Vector3d> true_posts;
  const nlohmann::json& knobs = truth["knobs"];
  const int every = static_cast<int>(knobs.value("post_every_trees", 0.0));
  const int per_row = static_cast<int>(knobs.value("trees_per_row", 0.0));
  const double spacing = knobs.value("tree_spacing_m", 1.0);
  for (int r = 0; every > 0 && r < static_cast<int>(knobs.value("rows", 0.0)); ++r) {
    std::vector<double> xs;
    for (int i = 0; i <= per_row; i += every) xs.push_back((i - 0.5) * spacing);
    if (xs.back() < (per_row - 0.5) * spacing - 1e-9) xs.push_back((per_row - 0.5) * spacing);
    for (const double x : xs) {
      const Eigen::Vector4d w(x, r * knobs.value("row_spacing_m", 3.5), 0.0, 1.0);
      true_posts.push_back((odom_from_world * w).head<3>());
    }
  }
  auto label = [&](const Eigen::Vector3d& p) {
    for (const TruthTree& t : trees) {
      if ((t.odom - p).head<2>().norm() < 0.2) return "is tree " + t.id;
    }
    for (const Eigen::Vector3d& q : true_posts) {
      if ((q - p).head<2>().norm() < 0.2) return std::string("is post");
    }
    return std::string("is nothing");
  };
  std::printf("candidates vs truth:\n");
  for (const auto& t : detection->trunks) {
    std::printf("  trunk canopy %4d %s%s\n", t.canopy_points, label(t.position).c_str(),
                t.off_lattice ? " off-lattice" : "");
  }
  for (const auto& t : detection->posts) {
    std::printf("  post  canopy %4d %s%s\n", t.canopy_points, label(t.position).c_str(),
                t.off_lattice ? " off-lattice" : "");
  }
  // Trees the session's map covers (some ground near them): a tree far outside is not counted.
  int found = 0, counted = 0, id_ok = 0, near = 0;
  std::vector<Eigen::Vector2d> offsets;  // detection - truth, matches within 0.3 m
  double max_error = 0.0;
  std::vector<bool> matched(trunk_positions.size(), false);
  std::printf("truth (session %d, odom frame):\n", session);
  for (const TruthTree& t : trees) {
    int near_map = 0;
    for (const Eigen::Vector3f& p : points) {
      near_map += (p.head<2>().cast<double>() - t.odom.head<2>()).norm() < 0.5;
      if (near_map > 50) break;
    }
    if (near_map <= 50) {
      std::printf("  %s (%7.3f %7.3f) outside the map\n", t.id.c_str(), t.odom.x(), t.odom.y());
      continue;
    }
    ++counted;
    int best = -1;
    double best_d = 1e9;
    for (size_t k = 0; k < trunk_positions.size(); ++k) {
      const double d = (trunk_positions[k].head<2>() - t.odom.head<2>()).norm();
      if (d < best_d) best_d = d, best = static_cast<int>(k);
    }
    double post_d = 1e9;
    for (const auto& p : detection->posts) {
      post_d = std::min(post_d, (p.position.head<2>() - t.odom.head<2>()).norm());
    }
    std::string id = "-";
    if (best >= 0) {
      for (const auto& e : layout) {
        if ((e.position - trunk_positions[best]).norm() < 1e-9) id = e.id;
      }
    }
    const bool ok = best_d <= 0.10;
    if (best_d <= 0.3) {
      matched[best] = true;
      offsets.push_back(trunk_positions[best].head<2>() - t.odom.head<2>());
      max_error = std::max(max_error, best_d);
      id_ok += id == t.id;
      ++near;
    }
    found += ok;
    const Eigen::Vector2d offset =
        best >= 0 ? Eigen::Vector2d(trunk_positions[best].head<2>() - t.odom.head<2>())
                  : Eigen::Vector2d::Zero();
    std::printf(
        "  %s (%7.3f %7.3f %7.3f): nearest trunk %.3f m (%+.3f %+.3f, id %s)%s, nearest post "
        "%.2f m\n",
        t.id.c_str(), t.odom.x(), t.odom.y(), t.odom.z(), best_d, offset.x(), offset.y(),
        id.c_str(), ok ? "" : "  MISSED", post_d);
  }
  int false_detections = 0;
  for (size_t k = 0; k < trunk_positions.size(); ++k) {
    if (matched[k]) continue;
    ++false_detections;
    std::printf("  false trunk (%7.3f %7.3f)\n", trunk_positions[k].x(), trunk_positions[k].y());
  }
  // Odometry drift shifts the whole map: a trunk seen from both sides of the row is the mean of
  // two drifted arcs, about the drift halfway through the walk, for every tree alike. The
  // residual after the session's median offset is the detector's own error.
  Eigen::Vector2d common = Eigen::Vector2d::Zero();
  double max_residual = 0.0;
  int found_residual = 0;
  if (!offsets.empty()) {
    std::vector<double> ox, oy;
    for (const Eigen::Vector2d& o : offsets) ox.push_back(o.x()), oy.push_back(o.y());
    std::nth_element(ox.begin(), ox.begin() + ox.size() / 2, ox.end());
    std::nth_element(oy.begin(), oy.begin() + oy.size() / 2, oy.end());
    common = Eigen::Vector2d(ox[ox.size() / 2], oy[oy.size() / 2]);
    for (const Eigen::Vector2d& o : offsets) {
      max_residual = std::max(max_residual, (o - common).norm());
      found_residual += (o - common).norm() <= 0.10;
    }
  }
  std::printf(
      "SUMMARY true %d within10cm %d max_err %.3f | common_offset (%+.3f %+.3f) within10cm_after "
      "%d max_residual %.3f | false %d ids_ok %d/%d posts %zu\n",
      counted, found, max_error, common.x(), common.y(), found_residual, max_residual,
      false_detections, id_ok, near, detection->posts.size());
  return 0;
}
