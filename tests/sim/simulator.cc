#include "simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "camera_renderer.h"
#include "default_rig.h"
#include "detection_table.h"
#include "fruit_masks.h"
#include "geometry/pose_interpolation.h"
#include "geometry/rig_calibration.h"
#include "gps_model.h"
#include "ground_truth.h"
#include "imu_model.h"
#include "lidar_scan.h"
#include "lighting.h"
#include "odometry_drift.h"
#include "orchard_model.h"
#include "ouster_beams.h"
#include "random.h"
#include "ray_caster.h"
#include "scenario.h"
#include "session_bag.h"
#include "session_world.h"
#include "trajectory.h"

namespace orchard::sim {
namespace {

enum class Event { kImu, kGps, kScan, kImage };

struct Progress {
  bool enabled;
  int session;
  int sessions;
  int last_percent = -1;
  void Update(double fraction) {
    if (!enabled) return;
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == last_percent) return;
    last_percent = percent;
    const int bar = percent / 4;
    std::fprintf(stderr, "\rsession %d/%d [%-25s] %3d%%", session + 1, sessions,
                 std::string(bar, '#').c_str(), percent);
    if (percent >= 100) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }
};

// The extrinsic as the calibration file and /tf_static state it: the true one with the
// calibration-error knobs applied.
geometry::Pose PublishedExtrinsic(const geometry::Pose& truth, const SimKnobs& knobs,
                                  uint64_t seed) {
  Rng rng(HashKey(seed, 0xca11b));
  const auto unit = [&]() {
    Eigen::Vector3d v(rng.Normal(), rng.Normal(), rng.Normal());
    return v.normalized();
  };
  geometry::Pose error = geometry::Pose::Identity();
  error.linear() =
      Eigen::AngleAxisd(knobs.calib_rotation_error_deg * M_PI / 180.0, unit()).toRotationMatrix();
  error.translation() = knobs.calib_translation_error_m * unit();
  return truth * error;
}

std::string SensorMetadataJson(int columns, double rate_hz) {
  std::string json = "{\"prod_line\": \"OS-0-128\", \"lidar_mode\": \"" + std::to_string(columns) +
                     "x" + std::to_string(static_cast<int>(rate_hz)) +
                     "\", \"beam_altitude_angles\": [";
  for (int i = 0; i < 128; ++i) json += (i ? ", " : "") + absl::StrCat(BeamAltitudeDeg(i));
  json += "], \"beam_azimuth_angles\": [";
  for (int i = 0; i < 128; ++i) json += (i ? ", " : "") + absl::StrCat(BeamAzimuthDeg(i));
  json += absl::StrCat(
      "], \"lidar_origin_to_beam_origin_mm\": 27.67, \"beam_to_lidar_transform\": "
      "[1, 0, 0, 27.67, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], \"lidar_to_sensor_transform\": "
      "[-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1], \"data_format\": "
      "{\"columns_per_frame\": ",
      columns,
      ", \"columns_per_packet\": 16, \"pixels_per_column\": 128, \"udp_profile_lidar\": "
      "\"RNG19_RFL8_SIG16_NIR16\"}, \"simulated\": true}");
  return json;
}

absl::Status WriteText(const std::string& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary);
  file << text;
  if (!file) return absl::DataLossError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

// Upright (rotated back), full size and a 0.45 preview small enough for docs.
void WriteUpright(const std::string& stem, const cv::Mat& bgr) {
  cv::Mat upright;
  cv::rotate(bgr, upright, cv::ROTATE_90_COUNTERCLOCKWISE);
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 9};
  cv::imwrite(stem + ".png", upright, params);
  cv::Mat preview;
  cv::resize(upright, preview, cv::Size(), 0.45, 0.45, cv::INTER_AREA);
  cv::imwrite(stem + "_preview.png", preview, params);
}

void SaveFrame(const std::string& dir, int index, const CameraFrame& frame, const cv::Mat& masks) {
  cv::Mat bgr;
  cv::cvtColor(frame.rgb, bgr, cv::COLOR_RGB2BGR);
  WriteUpright(absl::StrCat(dir, "/frame_", index), bgr);
  if (masks.empty()) return;
  cv::Mat overlay = bgr.clone();
  for (int y = 0; y < masks.rows; ++y) {
    for (int x = 0; x < masks.cols; ++x) {
      const uint16_t label = masks.at<uint16_t>(y, x);
      if (label == 0) continue;
      const uint64_t h = HashKey(label);
      const cv::Vec3b color(64 + h % 192, 64 + (h >> 8) % 192, 64 + (h >> 16) % 192);
      overlay.at<cv::Vec3b>(y, x) = 0.4 * overlay.at<cv::Vec3b>(y, x) + 0.6 * color;
    }
  }
  WriteUpright(absl::StrCat(dir, "/frame_", index, "_masks"), overlay);
}

}  // namespace

absl::Status SimOptions::Validate() const {
  if (out_dir.empty()) return absl::InvalidArgumentError("--out is required");
  return knobs.Validate();
}

absl::StatusOr<SimSummary> RunSimulation(const SimOptions& options) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  const auto started = std::chrono::steady_clock::now();
  const SimKnobs& knobs = options.knobs;
  std::error_code error;
  std::filesystem::create_directories(options.out_dir, error);
  if (error) return absl::InternalError(absl::StrCat("cannot create ", options.out_dir));
  if (!options.frames_dir.empty()) std::filesystem::create_directories(options.frames_dir, error);

  const uint64_t seed = options.seed;
  const OrchardModel model = GenerateOrchard(knobs, seed);
  const geometry::RigCalibration rig = DefaultRig();
  geometry::RigCalibration published = rig;
  published.camera = geometry::ScaledCamera(rig.camera, knobs.camera_scale);
  published.body_from_camera = PublishedExtrinsic(rig.body_from_camera, knobs, seed);
  const geometry::CameraModel camera = published.camera;
  const OusterBeams beams = MakeOusterBeams(static_cast<int>(knobs.lidar_columns));
  const double typical_radius_px =
      camera.fx * 0.5 * knobs.growth_final_diameter_m / (knobs.lane_distance_m + 0.3);

  SimSummary summary;
  std::vector<SessionTruth> truths;
  const int sessions = static_cast<int>(knobs.sessions);
  for (int s = 0; s < sessions; ++s) {
    const SessionWorld world = BuildSessionWorld(model, knobs, s, seed);
    const RayCaster caster(world.scene, model.bounds_min, model.bounds_max);
    const Trajectory trajectory(knobs, s, seed);
    const Lighting light = SessionLighting(knobs, s, seed);
    const CameraRenderer renderer(camera, knobs, model, world, light);
    const ImuModel imu(knobs, s, seed);
    const GpsModel gps(knobs, s, seed);
    OdometryDrift drift(knobs, s, seed);
    const double duration = trajectory.duration_s();

    SessionTruth truth;
    truth.index = s;
    truth.date = world.date;
    truth.duration_s = duration;
    truth.world_from_odom = geometry::GravityAligned(trajectory.WorldFromBody(0.0));
    const geometry::Pose odom_from_world = truth.world_from_odom.inverse();
    const std::string stem = absl::StrCat("session_", s, "_", world.date);
    const std::string bag_name = stem + ".bag";
    truth.bags.push_back(bag_name);
    const std::string bag_path = options.out_dir + "/" + bag_name;
    SessionBag bag;
    if (absl::Status status = bag.Open(bag_path); !status.ok()) return status;
    std::string detections = DetectionCsvHeader();
    const double t0 = static_cast<double>(EpochSeconds(world.date)) + 14 * 3600 + 600 * s;

    bag.WriteStaticTransforms(t0, {{"body", "camera", published.body_from_camera},
                                   {"body", "os_sensor", rig.body_from_lidar},
                                   {"os_sensor", "os_imu", geometry::Pose::Identity()}});
    const std::string metadata = SensorMetadataJson(beams.columns, knobs.lidar_rate_hz);
    bag.WriteMetadata(t0, metadata);
    absl::StatusOr<fusion::OusterSensorInfo> sensor = fusion::ParseOusterMetadata(metadata);
    if (!sensor.ok()) return sensor.status();

    std::vector<std::tuple<double, Event, int>> events;
    const double scan_period = 1.0 / knobs.lidar_rate_hz;
    for (int i = 0; i / knobs.imu_rate_hz <= duration; ++i) {
      events.emplace_back(i / knobs.imu_rate_hz, Event::kImu, i);
    }
    for (int i = 0; i / knobs.gps_rate_hz <= duration; ++i) {
      events.emplace_back(i / knobs.gps_rate_hz, Event::kGps, i);
    }
    for (int i = 0; i * scan_period + scan_period <= duration; ++i) {
      events.emplace_back(i * scan_period, Event::kScan, i);
    }
    const double half_exposure = 0.5e-3 * knobs.camera_exposure_ms;
    for (int i = 0; (i + 0.5) / knobs.camera_rate_hz <= duration; ++i) {
      events.emplace_back((i + 0.5) / knobs.camera_rate_hz, Event::kImage, i);
    }
    std::stable_sort(events.begin(), events.end(),
                     [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
    const int images_total =
        static_cast<int>(std::count_if(events.begin(), events.end(), [](const auto& e) {
          return std::get<1>(e) == Event::kImage;
        }));
    const std::vector<int> saved_frames = {images_total / 4, images_total / 2,
                                           3 * images_total / 4};

    LidarScan scan;
    std::vector<int> frames_visible(model.fruits.size(), 0);
    std::vector<int> frames_detectable(model.fruits.size(), 0);
    std::vector<double> best_fraction(model.fruits.size(), 0.0);
    Progress progress{options.progress, s, sessions};
    const uint64_t session_key = HashKey(seed, 0x5e5, static_cast<uint64_t>(s));
    for (const auto& [t, kind, i] : events) {
      const double stamp = t0 + t;
      const uint64_t key =
          HashKey(session_key, static_cast<uint64_t>(kind), static_cast<uint64_t>(i));
      switch (kind) {
        case Event::kImu:
          if (knobs.lidar_packets > 0) {
            bag.WriteImuPacket(stamp, imu.Sample(trajectory, t, key));
          } else {
            bag.WriteImu(stamp, imu.Sample(trajectory, t, key));
          }
          break;
        case Event::kGps:
          bag.WriteGps(stamp, gps.Fix(trajectory.WorldFromBody(t).translation(), t, key));
          break;
        case Event::kScan: {
          SimulateScan(caster, beams, trajectory, rig.body_from_lidar, t, knobs, key, scan);
          if (knobs.lidar_packets > 0) {
            bag.WritePackets(stamp, scan_period, i, scan, *sensor);
          } else {
            bag.WriteScan(stamp, scan);
          }
          ++summary.scans;
          const double end = t + scan_period;
          const Trajectory::Kinematics k = trajectory.KinematicsAt(end);
          const geometry::Pose odom = drift.Apply(odom_from_world * k.world_from_body);
          if (knobs.odometry > 0) {
            const Eigen::Matrix3d body_from_world = k.world_from_body.linear().transpose();
            bag.WriteOdometry(t0 + end, odom, body_from_world * k.velocity_world,
                              k.angular_velocity_body);
          }
          break;
        }
        case Event::kImage: {
          const geometry::Pose world_from_camera =
              trajectory.WorldFromBody(t) * rig.body_from_camera;
          const CameraFrame frame = renderer.Render(
              caster, world_from_camera,
              trajectory.WorldFromBody(t - half_exposure) * rig.body_from_camera,
              trajectory.WorldFromBody(t + half_exposure) * rig.body_from_camera, key);
          for (const FruitView& view : frame.views) {
            const double fraction = static_cast<double>(view.visible_px) / view.full_px;
            best_fraction[view.fruit] = std::max(best_fraction[view.fruit], fraction);
            if (view.visible_px >= knobs.gt_min_visible_px &&
                fraction >= knobs.gt_visible_fraction_min) {
              ++frames_visible[view.fruit];
              if (view.visible_px >= knobs.mask_min_area_px) ++frames_detectable[view.fruit];
            }
          }
          const double image_stamp = stamp + knobs.camera_stamp_offset_s;
          bag.WriteImage(image_stamp, frame.rgb, knobs.camera_bayer > 0);
          bag.WriteCameraInfo(image_stamp, camera);
          cv::Mat mask_labels;
          if (knobs.masks > 0) {
            FruitMasks masks = MakeFruitMasks(frame, model, knobs, typical_radius_px, key);
            bag.WriteMasks(image_stamp, masks.labels);
            AppendDetectionRows(i, image_stamp, masks, model, detections);
            mask_labels = masks.labels;
          }
          if (s == options.frames_session && !options.frames_dir.empty()) {
            for (size_t f = 0; f < saved_frames.size(); ++f) {
              if (saved_frames[f] == i) {
                SaveFrame(options.frames_dir, static_cast<int>(f), frame, mask_labels);
              }
            }
          }
          ++summary.images;
          progress.Update(t / duration);
          break;
        }
      }
    }
    progress.Update(1.0);
    bag.Close();
    truth.distance_m = drift.distance_m();
    for (size_t f = 0; f < model.fruits.size(); ++f) {
      const FruitState& state = world.fruits[f];
      if (!state.present) continue;
      FruitTruth fruit;
      fruit.fruit = static_cast<int>(f);
      fruit.position = state.center;
      fruit.diameter_m = state.diameter_m;
      fruit.red = state.red;
      fruit.frames_visible = frames_visible[f];
      fruit.frames_detectable = frames_detectable[f];
      fruit.best_visible_fraction = best_fraction[f];
      fruit.observable = frames_visible[f] >= knobs.gt_min_frames;
      summary.fruits_observable += fruit.observable ? 1 : 0;
      ++summary.fruits_total;
      truth.fruits.push_back(fruit);
    }
    if (knobs.masks > 0) {
      const std::string detections_path = options.out_dir + "/" + stem + "_detections.csv";
      if (absl::Status status = WriteText(detections_path, detections); !status.ok()) {
        return status;
      }
    }
    summary.bags.push_back(bag_path);
    summary.bag_bytes.push_back(std::filesystem::file_size(bag_path, error));
    truths.push_back(std::move(truth));
  }

  const std::string& dir = options.out_dir;
  if (absl::Status status =
          WriteText(dir + "/ground_truth.json",
                    GroundTruthJson(options.scenario, seed, knobs, model, truths));
      !status.ok()) {
    return status;
  }
  if (absl::Status status =
          WriteText(dir + "/trees.csv", TreesCsv(model, truths.front().world_from_odom));
      !status.ok()) {
    return status;
  }
  if (absl::Status status = WriteText(dir + "/trees_latlon.csv", TreesLatLonCsv(model, knobs));
      !status.ok()) {
    return status;
  }
  if (absl::Status status = geometry::WriteRigCalibration(dir + "/calibration.yaml", published);
      !status.ok()) {
    return status;
  }
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace orchard::sim
