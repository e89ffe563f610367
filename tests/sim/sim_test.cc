#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "absl/strings/str_split.h"
#include "camera_renderer.h"
#include "default_rig.h"
#include "fruit_masks.h"
#include "geometry/geodetic.h"
#include "geometry/rig_calibration.h"
#include "knobs.h"
#include "lidar_scan.h"
#include "odometry_drift.h"
#include "orchard_model.h"
#include "ouster_beams.h"
#include "ray_caster.h"
#include "scenario.h"
#include "session_world.h"
#include "trajectory.h"

namespace orchard::sim {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream buffer;
  buffer << file.rdbuf();
  return buffer.str();
}

std::string TempDir(const std::string& name) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("orchard_sim_test_" + name + "_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::remove_all(dir);
  return dir;
}

int RunSim(const std::string& args) {
  const std::string command = std::string(ORCHARD_SIM_BINARY) + " " + args + " --quiet";
  return std::system(command.c_str());
}

// --- knobs and scenarios ---

TEST(KnobsTest, ScenariosValidate) {
  for (const std::string& name : ScenarioNames()) {
    const absl::StatusOr<SimKnobs> knobs = ScenarioKnobs(name);
    ASSERT_TRUE(knobs.ok());
    EXPECT_TRUE(knobs->Validate().ok()) << name;
  }
  EXPECT_FALSE(ScenarioKnobs("forest").ok());
}

TEST(KnobsTest, SetOverridesByName) {
  SimKnobs knobs;
  ASSERT_TRUE(SetKnob(knobs, "mask_miss_rate=0.25").ok());
  EXPECT_DOUBLE_EQ(knobs.mask_miss_rate, 0.25);
  ASSERT_TRUE(SetKnob(knobs, "odom.drift-percent=1.5").ok());
  EXPECT_DOUBLE_EQ(knobs.odom_drift_percent, 1.5);
  EXPECT_FALSE(SetKnob(knobs, "no_such_knob=1").ok());
  EXPECT_FALSE(SetKnob(knobs, "mask_miss_rate=abc").ok());
  knobs.lidar_columns = 100;
  EXPECT_FALSE(knobs.Validate().ok());
}

TEST(ScenarioTest, DatesAreTheRealSeason) {
  const std::vector<std::string> dates = SessionDates(4);
  ASSERT_EQ(dates.size(), 4u);
  EXPECT_EQ(dates.front(), "2024-06-12");
  EXPECT_EQ(dates.back(), "2024-08-13");
  EXPECT_EQ(SessionDates(8).back(), "2024-09-10");
  EXPECT_EQ(DayOfYear("2024-06-12"), 164);
}

// --- beams ---

TEST(OusterBeamsTest, MatchTheRealMetadata) {
  const std::string path =
      std::string(ORCHARD_SHARED_DIR) + "/data/orchard-rig/ouster_os0_128_2048x10_metadata.json";
  ASSERT_TRUE(std::filesystem::exists(path)) << "no " << path << " (../shared beside the checkout)";
  const nlohmann::json metadata = nlohmann::json::parse(ReadFile(path));
  for (int i = 0; i < 128; ++i) {
    EXPECT_NEAR(BeamAltitudeDeg(i), metadata["beam_altitude_angles"][i].get<double>(), 1e-9);
    EXPECT_NEAR(BeamAzimuthDeg(i), metadata["beam_azimuth_angles"][i].get<double>(), 1e-9);
  }
  const OusterBeams beams = MakeOusterBeams(1024);
  // Top beam looks up by its altitude angle.
  EXPECT_NEAR(std::asin(beams.direction[0].z()) * 180 / M_PI, 46.15, 1e-9);
}

// --- physics: first surface ---

Scene TwoWalls() {
  Scene scene;
  scene.discs.push_back({{3.0, 0.0, 1.5}, {-1.0, 0.0, 0.0}, 0.5, 0});
  scene.discs.push_back({{5.0, 0.0, 1.5}, {-1.0, 0.0, 0.0}, 2.0, 1});
  return scene;
}

TEST(RayCasterTest, StopsAtTheFirstSurface) {
  const Scene scene = TwoWalls();
  const RayCaster caster(scene, {-1, -3, 0}, {6, 3, 4});
  const Hit near = caster.Cast({0, 0, 1.5}, {1, 0, 0});
  EXPECT_EQ(near.material, Material::kLeaf);
  EXPECT_EQ(near.index, 0);
  EXPECT_NEAR(near.t, 3.0, 1e-9);
  const Hit far = caster.Cast({0, 0.8, 1.5}, {1, 0, 0});  // passes beside the small disc
  EXPECT_EQ(far.index, 1);
  EXPECT_NEAR(far.t, 5.0, 1e-9);
  const Hit ground = caster.Cast({0, 0, 1.5}, Eigen::Vector3d(0.3, 0, -1).normalized());
  EXPECT_EQ(ground.material, Material::kGround);
  EXPECT_NEAR(ground.t, 1.5 / Eigen::Vector3d(0.3, 0, -1).normalized().z() * -1, 1e-9);
  const Hit sky = caster.Cast({0, 0, 1.5}, {0, 0, 1});
  EXPECT_EQ(sky.material, Material::kNone);
}

TEST(LidarScanTest, RaysStopAtTheFirstSurface) {
  SimKnobs knobs;
  knobs.lidar_dropout = 0.0;
  knobs.lidar_range_noise_m = 0.0;
  const Trajectory trajectory(knobs, 0, 1);
  const geometry::Pose start = trajectory.WorldFromBody(0.0);
  const Eigen::Vector3d facing = start.linear().col(0);
  // A small leaf 3 m in front of the sensor and a large wall 5 m in front, both facing it.
  Scene scene;
  const Eigen::Vector3d near_centre = start * Eigen::Vector3d(3.0, 0.0, 0.0);
  scene.discs.push_back({near_centre, -facing, 0.5, 0});
  scene.discs.push_back({start * Eigen::Vector3d(5.0, 0.0, 0.0), -facing, 3.0, 1});
  const RayCaster caster(scene, near_centre.array() - 6.0, near_centre.array() + 6.0);
  const OusterBeams beams = MakeOusterBeams(512);
  LidarScan scan;
  SimulateScan(caster, beams, trajectory, geometry::Pose::Identity(), 0.0, knobs, 7, scan);
  int on_near = 0;
  int on_far = 0;
  for (int u = 0; u < scan.rows; ++u) {
    for (int v = 0; v < scan.columns; ++v) {
      const size_t i = static_cast<size_t>(u) * scan.columns + v;
      const OusterPoint& p = scan.points[i];
      if (p.range == 0) continue;
      const geometry::Pose pose = trajectory.WorldFromBody(p.t * 1e-9);
      const Eigen::Vector3d origin = pose * beams.offset[i];
      const Eigen::Vector3d point = pose * Eigen::Vector3d(p.x, p.y, p.z);
      EXPECT_NEAR((point - origin).norm(), p.range / 1000.0, 2e-3);
      const double depth = (point - near_centre).dot(facing);
      if (std::abs(depth) < 0.01) {
        ++on_near;
        continue;
      }
      if (point.z() < 0.01) continue;  // ground
      ++on_far;
      // The segment to a far point must not cross the near leaf.
      const Eigen::Vector3d dir = (point - origin).normalized();
      const double t = (near_centre - origin).dot(facing) / dir.dot(facing);
      EXPECT_GT((origin + t * dir - near_centre).norm(), 0.5 - 1e-6);
    }
  }
  EXPECT_GT(on_near, 100);
  EXPECT_GT(on_far, 1000);
}

// --- physics: occlusion in the masks, projection of ground truth ---

struct MiniWorld {
  SimKnobs knobs;
  OrchardModel model;
  SessionWorld world;
};

// One tree slot, one fruit 2 m in front of the camera, optionally a leaf in front of it.
MiniWorld FruitBehindLeaf(bool with_leaf) {
  MiniWorld w;
  w.knobs.rows = 1;
  w.knobs.trees_per_row = 1;
  w.knobs.sessions = 1;
  w.knobs.camera_noise_dn = 0;
  w.knobs.mask_miss_rate = 0;
  w.knobs.mask_false_positive_rate = 0;
  w.knobs.mask_leakage_px = 0;
  w.knobs.mask_noise_px = 0;
  w.model.trees.push_back({"T01", "R1", {0, 5, 0}, 0.5});
  FruitSpec fruit;
  fruit.id = "F00001";
  fruit.anchor = {2.0, 0.0, 1.5};
  w.model.fruits.push_back(fruit);
  w.model.dates = {"2024-08-13"};
  w.world.date = "2024-08-13";
  w.world.fruits.push_back({true, fruit.anchor, 0.07, 0.8});
  w.world.scene.spheres.push_back({fruit.anchor, 0.035, 0});
  if (with_leaf) {
    LeafSpec leaf;
    leaf.center = {1.8, 0.0, 1.5};
    leaf.normal = {-1, 0, 0};
    leaf.radius_m = 0.06;
    w.model.leaves.push_back(leaf);
    w.world.scene.discs.push_back({leaf.center, leaf.normal, leaf.radius_m, 0});
  }
  return w;
}

// Camera at the origin, 1.5 m up, optical axis +x (the rig mounted on a body facing +x).
geometry::Pose CameraFacingX() {
  return geometry::MakePoseXyzRpy({0, 0, 1.5}, 0, 0, 0) * DefaultRig().body_from_camera;
}

TEST(CameraRendererTest, FruitHiddenBehindLeafIsNotInTheMask) {
  const geometry::CameraModel camera = geometry::ScaledCamera(DefaultRig().camera, 0.2);
  for (const bool with_leaf : {false, true}) {
    const MiniWorld w = FruitBehindLeaf(with_leaf);
    const RayCaster caster(w.world.scene, {-1, -1, 0}, {3, 1, 3});
    const CameraRenderer renderer(camera, w.knobs, w.model, w.world, Lighting{});
    const geometry::Pose pose = CameraFacingX();
    const CameraFrame frame = renderer.Render(caster, pose, pose, pose, 1);
    const FruitMasks masks = MakeFruitMasks(frame, w.model, w.knobs, 5.0, 1);
    ASSERT_EQ(frame.views.size(), 1u);
    EXPECT_GT(frame.views[0].full_px, 20);
    if (with_leaf) {
      EXPECT_EQ(frame.views[0].visible_px, 0);
      EXPECT_EQ(masks.detections, 0);
      EXPECT_EQ(cv::countNonZero(masks.labels), 0);
    } else {
      EXPECT_EQ(frame.views[0].visible_px, frame.views[0].full_px);
      EXPECT_EQ(masks.detections, 1);
      EXPECT_EQ(cv::countNonZero(masks.labels), frame.views[0].visible_px);
    }
  }
}

TEST(CameraRendererTest, GroundTruthProjectsOntoRenderedFruitCentres) {
  const absl::StatusOr<SimKnobs> tiny = ScenarioKnobs("tiny");
  ASSERT_TRUE(tiny.ok());
  SimKnobs knobs = *tiny;
  knobs.camera_scale = 0.25;
  const OrchardModel model = GenerateOrchard(knobs, 3);
  const SessionWorld world = BuildSessionWorld(model, knobs, 1, 3);
  const RayCaster caster(world.scene, model.bounds_min, model.bounds_max);
  const Trajectory trajectory(knobs, 1, 3);
  const geometry::RigCalibration rig = DefaultRig();
  const geometry::CameraModel camera = geometry::ScaledCamera(rig.camera, knobs.camera_scale);
  // The calibration file as the simulator writes it gives the same projection.
  const absl::StatusOr<geometry::RigCalibration> published =
      geometry::ParseRigCalibration(geometry::RigCalibrationToYaml({camera, rig.body_from_camera}));
  ASSERT_TRUE(published.ok()) << published.status();
  const CameraRenderer renderer(camera, knobs, model, world, Lighting{});
  int checked = 0;
  for (const double t : {2.0, 4.0, 9.0}) {
    const geometry::Pose world_from_camera =
        trajectory.WorldFromBody(t) * published->body_from_camera;
    const CameraFrame frame =
        renderer.Render(caster, world_from_camera, world_from_camera, world_from_camera, 5);
    for (const FruitView& view : frame.views) {
      if (view.visible_px != view.full_px || view.full_px < 30) continue;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      int n = 0;
      for (int y = 0; y < frame.fruit_labels.rows; ++y) {
        for (int x = 0; x < frame.fruit_labels.cols; ++x) {
          if (frame.fruit_labels.at<int32_t>(y, x) == view.fruit) {
            sum += Eigen::Vector2d(x, y);
            ++n;
          }
        }
      }
      const auto projected = geometry::Project(
          published->camera, world_from_camera.inverse() * world.fruits[view.fruit].center);
      ASSERT_TRUE(projected.has_value());
      EXPECT_LT((sum / n - *projected).norm(), 1.0) << "fruit " << view.fruit;
      ++checked;
    }
  }
  EXPECT_GT(checked, 3);
}

// --- drift and growth follow the knobs ---

TEST(OdometryDriftTest, PositionAndHeadingDriftFollowTheKnobs) {
  SimKnobs knobs;
  knobs.odom_drift_percent = 0.5;
  knobs.odom_yaw_drift_deg_per_100m = 1.0;
  OdometryDrift drift(knobs, 0, 9);
  geometry::Pose last;
  for (int i = 0; i <= 2000; ++i) {
    last = drift.Apply(geometry::MakePoseXyzRpy({0.05 * i, 0, 0}, 0, 0, 0));
  }
  EXPECT_NEAR(drift.distance_m(), 100.0, 1e-9);
  EXPECT_NEAR((last.translation() - Eigen::Vector3d(100, 0, 0)).norm(), 0.5, 1e-6);
  EXPECT_NEAR(std::abs(geometry::YawOf(last)) * 180 / M_PI, 1.0, 1e-6);
}

TEST(GrowthTest, DiameterFollowsTheSigmoidAndColourTurns) {
  SimKnobs knobs;
  FruitSpec fruit;
  fruit.final_diameter_m = 0.075;
  fruit.growth_midpoint_doy = 182;
  fruit.color_change_doy = 205;
  fruit.red_max = 1.0;
  EXPECT_NEAR(FruitDiameter(knobs, fruit, 182), 0.5 * (knobs.growth_start_diameter_m + 0.075),
              1e-12);
  EXPECT_NEAR(FruitDiameter(knobs, fruit, DayOfYear("2024-06-12")), 0.025, 0.004);
  EXPECT_GT(FruitDiameter(knobs, fruit, DayOfYear("2024-08-13")), 0.065);
  EXPECT_LT(FruitRedness(knobs, fruit, 170), 0.05);
  EXPECT_GT(FruitRedness(knobs, fruit, 240), 0.95);
  knobs.growth_tau_days = 5;
  EXPECT_GT(FruitDiameter(knobs, fruit, 200), 0.07);
}

TEST(OrchardModelTest, FruitCountsClustersAndDrops) {
  const absl::StatusOr<SimKnobs> season = ScenarioKnobs("season");
  ASSERT_TRUE(season.ok());
  const OrchardModel model = GenerateOrchard(*season, 1);
  EXPECT_EQ(model.trees.size(), 60u);
  int initial = 0;
  int clustered = 0;
  int dropped = 0;
  for (const FruitSpec& f : model.fruits) {
    if (f.born_session > 0) continue;
    ++initial;
    clustered += f.cluster >= 0;
    dropped += f.gone_session < 5;
  }
  EXPECT_GT(initial, 1500);
  EXPECT_LT(initial, 2100);
  EXPECT_NEAR(static_cast<double>(clustered) / initial, 0.3, 0.08);
  EXPECT_GT(dropped, initial / 5);  // about 10 % per interval over 4 intervals
  for (const FruitSpec& f : model.fruits) {
    EXPECT_GE(f.anchor.z(), 0.4);
    EXPECT_LE(f.anchor.z(), 3.1);
  }
}

// --- the binary: outputs, schema, determinism ---

// Each row of the detections table is a label of that stamp's /fruit_masks image: its area and
// pixel mean, and fruit ids of the session's ground truth. Returns the rows read.
int ExpectDetectionsMatchMasks(const std::string& bag_path, const std::string& csv,
                               const nlohmann::json& session) {
  struct Label {
    double u = 0, v = 0;
    int64_t area = 0;
  };
  std::map<std::pair<int, int>, Label> labels;  // (image, label)
  std::vector<double> stamps;
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/fruit_masks"))) {
    const auto image = m.instantiate<sensor_msgs::Image>();
    const int index = static_cast<int>(stamps.size());
    stamps.push_back(image->header.stamp.toSec());
    for (uint32_t y = 0; y < image->height; ++y) {
      for (uint32_t x = 0; x < image->width; ++x) {
        uint16_t k;
        std::memcpy(&k, image->data.data() + y * image->step + 2 * x, 2);
        if (k == 0) continue;
        Label& l = labels[{index, k}];
        l.u += x;
        l.v += y;
        ++l.area;
      }
    }
  }
  std::set<std::string> ids;
  for (const auto& fruit : session["fruits"]) ids.insert(fruit["id"].get<std::string>());
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "image,stamp,label,u,v,area_px,visible_px,full_px,depth_m,fruits");
  int rows = 0, false_positives = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = absl::StrSplit(line, ',');
    if (f.size() != 10u) {
      ADD_FAILURE() << line;
      continue;
    }
    ++rows;
    const int image = std::stoi(f[0]);
    if (image < 0 || image >= static_cast<int>(stamps.size())) {
      ADD_FAILURE() << "no such image: " << line;
      continue;
    }
    EXPECT_NEAR(std::stod(f[1]), stamps[image], 1e-6) << line;
    const auto it = labels.find({image, std::stoi(f[2])});
    if (it == labels.end()) {
      ADD_FAILURE() << "no such label in the masks: " << line;
      continue;
    }
    const Label& l = it->second;
    EXPECT_EQ(std::stoll(f[5]), l.area) << line;
    EXPECT_NEAR(std::stod(f[3]), l.u / l.area, 1e-3) << line;
    EXPECT_NEAR(std::stod(f[4]), l.v / l.area, 1e-3) << line;
    const int visible = std::stoi(f[6]), full = std::stoi(f[7]);
    if (f[9].empty()) {
      ++false_positives;
      EXPECT_EQ(full, 0) << line;
    } else {
      // The mask is the visible pixels grown or eroded by a pixel or two.
      EXPECT_GT(visible, 0) << line;
      EXPECT_LE(visible, full) << line;
      EXPECT_GT(std::stod(f[8]), 0.3) << line;
    }
    for (const absl::string_view id : absl::StrSplit(f[9], ';', absl::SkipEmpty())) {
      EXPECT_TRUE(ids.count(std::string(id))) << line;
    }
  }
  EXPECT_EQ(static_cast<size_t>(rows), labels.size()) << "every label has a row";
  EXPECT_LT(false_positives, rows);
  return rows;
}

TEST(OrchardSimBinaryTest, WritesTheInterfaceAndIsDeterministic) {
  const std::string a = TempDir("a");
  const std::string b = TempDir("b");
  const std::string knobs =
      "--set trees_per_row=2 --set camera_scale=0.1 --set walk_speed_mps=1.6 "
      "--set lidar_columns=512 --set lidar_rate_hz=5";
  ASSERT_EQ(RunSim("--scenario tiny --seed 5 --out " + a + " " + knobs), 0);
  ASSERT_EQ(RunSim("--scenario tiny --seed 5 --out " + b + " " + knobs), 0);
  const std::string truth = ReadFile(a + "/ground_truth.json");
  EXPECT_EQ(truth, ReadFile(b + "/ground_truth.json"));
  EXPECT_EQ(ReadFile(a + "/session_0_2024-07-19.bag"), ReadFile(b + "/session_0_2024-07-19.bag"));
  const nlohmann::json json = nlohmann::json::parse(truth);
  EXPECT_EQ(json["scenario"], "tiny");
  EXPECT_EQ(json["seed"], 5);
  EXPECT_EQ(json["trees"].size(), 2u);
  ASSERT_EQ(json["sessions"].size(), 2u);
  std::map<std::string, double> diameter0;
  for (const auto& session : json["sessions"]) {
    ASSERT_EQ(session["bags"].size(), 1u);
    EXPECT_TRUE(std::filesystem::exists(a + "/" + session["bags"][0].get<std::string>()));
    EXPECT_EQ(session["world_from_odom"].size(), 4u);
    EXPECT_GT(session["fruits"].size(), 20u);
    for (const auto& fruit : session["fruits"]) {
      EXPECT_TRUE(fruit.contains("id") && fruit.contains("tree") && fruit.contains("position") &&
                  fruit.contains("diameter_m") && fruit.contains("observable") &&
                  fruit.contains("frames_visible") && fruit.contains("frames_detectable"));
      EXPECT_LE(fruit["frames_detectable"].get<int>(), fruit["frames_visible"].get<int>());
      const std::string id = fruit["id"];
      const double d = fruit["diameter_m"];
      if (session["index"] == 0) {
        diameter0[id] = d;
      } else if (diameter0.count(id)) {
        EXPECT_GT(d, diameter0[id]) << id;  // July 19 -> August 13: growing
      }
    }
  }
  EXPECT_NE(json["sessions"][0]["world_from_odom"], json["sessions"][1]["world_from_odom"]);
  const std::string trees = ReadFile(a + "/trees.csv");
  EXPECT_EQ(trees.rfind("tree_id,row,x,y,z\n", 0), 0u);
  // The lat/lon layout is the same trees: distances between them agree with the x/y layout's.
  const std::string latlon = ReadFile(a + "/trees_latlon.csv");
  EXPECT_EQ(latlon.rfind("tree_id,row,lat,lon\n", 0), 0u);
  auto rows = [](const std::string& csv) {
    std::vector<std::vector<double>> out;
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::istringstream fields(line);
      std::string f;
      for (int c = 0; std::getline(fields, f, ','); ++c) {
        if (c >= 2) v.push_back(std::stod(f));
      }
      out.push_back(v);
    }
    return out;
  };
  const auto xy = rows(trees), ll = rows(latlon);
  ASSERT_EQ(xy.size(), ll.size());
  ASSERT_GE(xy.size(), 2u);
  const geometry::LocalTangentPlane plane({ll[0][0], ll[0][1], 0.0});
  for (size_t i = 1; i < xy.size(); ++i) {
    const double d_xy = std::hypot(xy[i][0] - xy[0][0], xy[i][1] - xy[0][1]);
    const Eigen::Vector3d enu = plane.ToEnu({ll[i][0], ll[i][1], 0.0});
    EXPECT_NEAR(enu.head<2>().norm(), d_xy, 0.005) << i;
  }
  const absl::StatusOr<geometry::RigCalibration> calibration =
      geometry::LoadRigCalibration(a + "/calibration.yaml");
  ASSERT_TRUE(calibration.ok()) << calibration.status();
  EXPECT_EQ(calibration->camera.width, 245);

  rosbag::Bag bag(a + "/session_0_2024-07-19.bag", rosbag::bagmode::Read);
  std::map<std::string, int> counts;
  std::map<std::string, std::string> types;
  std::vector<ros::Time> image_stamps;
  std::vector<ros::Time> mask_stamps;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    ++counts[m.getTopic()];
    types[m.getTopic()] = m.getDataType();
    if (m.getTopic() == "/ouster/points" && counts[m.getTopic()] == 1) {
      const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
      ASSERT_NE(cloud, nullptr);
      EXPECT_EQ(cloud->height, 128u);
      EXPECT_EQ(cloud->width, 512u);
      EXPECT_EQ(cloud->point_step, 48u);
      EXPECT_EQ(cloud->header.frame_id, "os_sensor");
      std::vector<std::string> names;
      for (const auto& field : cloud->fields) names.push_back(field.name);
      EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "t", "reflectivity",
                                                 "ring", "ambient", "range"}));
    }
    if (m.getTopic() == "/spinnaker/image_raw") {
      const auto image = m.instantiate<sensor_msgs::Image>();
      EXPECT_EQ(image->encoding, "rgb8");
      image_stamps.push_back(image->header.stamp);
    }
    if (m.getTopic() == "/fruit_masks") {
      const auto image = m.instantiate<sensor_msgs::Image>();
      EXPECT_EQ(image->encoding, "mono16");
      mask_stamps.push_back(image->header.stamp);
    }
  }
  EXPECT_EQ(types["/ouster/points"], "sensor_msgs/PointCloud2");
  EXPECT_EQ(types["/ouster/imu"], "sensor_msgs/Imu");
  EXPECT_EQ(types["/spinnaker/camera_info"], "sensor_msgs/CameraInfo");
  EXPECT_EQ(types["/Odometry"], "nav_msgs/Odometry");
  EXPECT_EQ(types["/gps/fix"], "sensor_msgs/NavSatFix");
  EXPECT_EQ(types["/tf_static"], "tf2_msgs/TFMessage");
  EXPECT_EQ(counts["/tf_static"], 1);
  EXPECT_GT(counts["/ouster/points"], 30);
  EXPECT_EQ(counts["/Odometry"], counts["/ouster/points"]);
  EXPECT_GT(counts["/ouster/imu"], 9 * counts["/ouster/points"]);
  EXPECT_EQ(image_stamps, mask_stamps);
  EXPECT_GT(image_stamps.size(), 10u);
  bag.close();
  const std::string detections = ReadFile(a + "/session_0_2024-07-19_detections.csv");
  EXPECT_EQ(detections, ReadFile(b + "/session_0_2024-07-19_detections.csv"));
  EXPECT_GT(
      ExpectDetectionsMatchMasks(a + "/session_0_2024-07-19.bag", detections, json["sessions"][0]),
      10);
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

// An unsynchronised camera: its messages are stamped later than their exposure, nothing else
// moves.
TEST(OrchardSimBinaryTest, CameraStampOffsetDelaysTheCameraMessagesOnly) {
  const std::string knobs =
      "--scenario tiny --seed 5 --set sessions=1 --set trees_per_row=2 --set camera_scale=0.1 "
      "--set walk_speed_mps=1.6 --set lidar_columns=512 --set lidar_rate_hz=5";
  const std::string a = TempDir("stamp0");
  const std::string b = TempDir("stamp30");
  ASSERT_EQ(RunSim(knobs + " --out " + a), 0);
  ASSERT_EQ(RunSim(knobs + " --set camera_stamp_offset_s=0.03 --out " + b), 0);
  auto stamps = [](const std::string& dir) {
    std::map<std::string, std::vector<double>> out;
    rosbag::Bag bag(dir + "/session_0_2024-08-13.bag", rosbag::bagmode::Read);  // one session
    for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
      if (m.getTopic() == "/spinnaker/image_raw" || m.getTopic() == "/fruit_masks") {
        out[m.getTopic()].push_back(m.instantiate<sensor_msgs::Image>()->header.stamp.toSec());
      } else if (m.getTopic() == "/spinnaker/camera_info") {
        out[m.getTopic()].push_back(m.instantiate<sensor_msgs::CameraInfo>()->header.stamp.toSec());
      } else if (m.getTopic() == "/ouster/points") {
        out[m.getTopic()].push_back(
            m.instantiate<sensor_msgs::PointCloud2>()->header.stamp.toSec());
      }
    }
    return out;
  };
  const auto sa = stamps(a), sb = stamps(b);
  for (const std::string topic :
       {"/spinnaker/image_raw", "/fruit_masks", "/spinnaker/camera_info", "/ouster/points"}) {
    SCOPED_TRACE(topic);
    ASSERT_EQ(sa.at(topic).size(), sb.at(topic).size());
    ASSERT_GT(sa.at(topic).size(), 10u);
    const double offset = topic == "/ouster/points" ? 0.0 : 0.03;
    for (size_t i = 0; i < sa.at(topic).size(); ++i) {
      EXPECT_NEAR(sb.at(topic)[i] - sa.at(topic)[i], offset, 1e-6) << i;
    }
  }
  EXPECT_EQ(SimKnobs{}.camera_stamp_offset_s, 0.0);
  SimKnobs bad;
  bad.camera_stamp_offset_s = 2.0;
  EXPECT_FALSE(bad.Validate().ok());
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

}  // namespace
}  // namespace orchard::sim
