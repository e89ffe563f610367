// Simulator bags (orchard-sim --scenario tiny) through the CLI and the server.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "absl/strings/str_cat.h"
#include "geometry/geodetic.h"
#include "tests/integration/cli_runner.h"
#include "tests/integration/server_test.h"

namespace orchard::integration {
namespace {

using nlohmann::json;

class SimulatorBagTest : public ServerTest {
 protected:
  // Runs orchard-sim --scenario tiny into a scratch directory; returns it ("" on failure).
  std::string SimulateTiny(const std::string& seed, std::vector<std::string> sets = {},
                           const std::string& name = "sim") {
    const std::string out = ScratchFile(name);
    std::vector<std::string> args = {ORCHARD_SIM_PATH, "--scenario", "tiny", "--seed", seed};
    for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
    args.insert(args.end(), {"--out", out});
    const CliResult sim = RunProgram(args, {}, std::chrono::seconds(300));
    EXPECT_EQ(sim.exit_code, 0) << Describe(sim);
    return sim.exit_code == 0 ? out : "";
  }

  // Uploads a simulated session's bags to `orchard` and returns its job's result.
  // `err`, when given, receives the CLI's stderr.
  json UploadSession(const std::string& sim_dir, const json& session, const std::string& orchard,
                     const std::vector<std::string>& params = {}, std::string* err = nullptr) {
    std::vector<std::string> args = {"--json", "upload"};
    for (const json& bag : session["bags"]) args.push_back(sim_dir + "/" + bag.get<std::string>());
    args.insert(args.end(), {"--orchard", orchard, "--date", session["date"], "--wait"});
    for (const std::string& p : params) args.insert(args.end(), {"--param", p});
    const CliResult up = RunCliAgainst(*server_, args);
    EXPECT_EQ(up.exit_code, 0) << Describe(up);
    if (err) *err = up.err;
    if (up.exit_code != 0) return json::object();
    const json uploaded = json::parse(up.out);
    EXPECT_EQ(uploaded["state"], "succeeded");
    const CliResult shown =
        RunCliAgainst(*server_, {"--json", "jobs", "show", uploaded["job"].get<std::string>()});
    EXPECT_EQ(shown.exit_code, 0) << Describe(shown);
    return json::parse(shown.out)["result"];
  }

  // `orchard eval` of the orchard's export against the simulation's ground truth (the --json
  // report; empty on failure).
  json EvalOrchard(const std::string& orchard, const std::string& sim_dir) {
    const std::string exported = ScratchFile(orchard + "_eval_export.json");
    const CliResult exp = RunCliAgainst(
        *server_, {"export", "--orchard", orchard, "--format", "json", "--out", exported});
    EXPECT_EQ(exp.exit_code, 0) << Describe(exp);
    const CliResult eval = RunProgram({ORCHARD_CLI_PATH, "--json", "eval", "--truth",
                                       sim_dir + "/ground_truth.json", "--export", exported},
                                      {}, std::chrono::seconds(120));
    EXPECT_EQ(eval.exit_code, 0) << Describe(eval);
    return eval.exit_code == 0 ? json::parse(eval.out) : json::object();
  }
};

// How many of a session's exported fruits carry the tree whose truth trunk is nearest to them
// (x-y, world frame): a layout placed one tree off, or back to front, disagrees for most.
int FruitsOnTheirNearestTree(const json& truth, const json& truth_session, const json& fruits) {
  const json& w = truth_session["world_from_odom"];
  int agree = 0;
  for (const json& f : fruits) {
    if (!f["tree"].is_string()) continue;
    const json& p = f["position"];
    double world[2];
    for (int r = 0; r < 2; ++r) {
      world[r] = w[r][3].get<double>();
      for (int c = 0; c < 3; ++c) world[r] += w[r][c].get<double>() * p[c].get<double>();
    }
    std::string nearest;
    double best = 1e9;
    for (const json& t : truth["trees"]) {
      const double d = std::hypot(world[0] - t["position"][0].get<double>(),
                                  world[1] - t["position"][1].get<double>());
      if (d < best) best = d, nearest = t["id"];
    }
    agree += nearest == f["tree"].get<std::string>();
  }
  return agree;
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

// The tiny scenario (3 trees, ~60 observable fruits per session) with its simulated detector's
// masks. Bounds are looser than the accuracy targets of the row/season benchmark (BENCHMARK.md):
// one miscounted fruit is already 1.5 % here.
constexpr double kMaxCountErrorPercent = 10.0;
constexpr double kMaxMedianPositionErrorM = 0.03;
constexpr double kMaxSizeMaeCm = 1.0;

// One session of an `orchard eval` report within the bounds above.
void ExpectTinySessionFound(const json& s) {
  const json& count = s["count"];
  EXPECT_GT(count["estimated"].get<int>(), 0);
  EXPECT_LE(count["abs_error_percent"].get<double>(), kMaxCountErrorPercent) << s.dump();
  EXPECT_LE(s["position_error_m"]["median"].get<double>(), kMaxMedianPositionErrorM);
  EXPECT_LE(s["size_abs_error_cm"]["mean"].get<double>(), kMaxSizeMaeCm);
  EXPECT_GE(s["matching"]["matched"].get<int>(), count["estimated"].get<int>() * 8 / 10);
}

TEST_F(SimulatorBagTest, TinyScenarioSessionsAreProcessed) {
  const std::string out = SimulateTiny("1");
  ASSERT_FALSE(out.empty());
  std::ifstream truth_file(out + "/ground_truth.json");
  const json truth = json::parse(truth_file);
  ASSERT_EQ(truth["sessions"].size(), 2u);

  std::set<std::string> dates;
  for (const json& session : truth["sessions"]) {
    std::vector<std::string> args = {"--json", "upload"};
    for (const json& bag : session["bags"]) args.push_back(out + "/" + bag.get<std::string>());
    const std::string date = session["date"];
    dates.insert(date);
    args.insert(args.end(), {"--orchard", "tiny", "--date", date, "--wait"});
    const CliResult up = RunCliAgainst(*server_, args);
    ASSERT_EQ(up.exit_code, 0) << Describe(up);
    const json result = json::parse(up.out);
    EXPECT_EQ(result["state"], "succeeded");
    EXPECT_EQ(result["bags"].size(), session["bags"].size());
  }

  const CliResult listed =
      RunCliAgainst(*server_, {"--json", "sessions", "list", "--orchard", "tiny"});
  ASSERT_EQ(listed.exit_code, 0) << Describe(listed);
  const json sessions = json::parse(listed.out)["sessions"];
  ASSERT_EQ(sessions.size(), 2u);
  std::set<std::string> listed_dates;
  for (const json& s : sessions) {
    listed_dates.insert(s["date"].get<std::string>());
    EXPECT_EQ(s["state"], "done");
  }
  EXPECT_EQ(listed_dates, dates);

  // The fruits the server found, scored against the simulator's ground truth.
  const json report = EvalOrchard("tiny", out);
  ASSERT_EQ(report["sessions"].size(), 2u);
  for (const json& s : report["sessions"]) {
    SCOPED_TRACE(s["date"].get<std::string>());
    ExpectTinySessionFound(s);
    EXPECT_EQ(s["estimated_without_tree"].get<int>(), 0);
  }
}

// The public dataset's raw bags hold Ouster packets, not point clouds: the same simulated session
// recorded both ways gives the same scans and the same fruits (the packets round ranges to 1 mm,
// so positions agree to millimetres, not bits, and a few tracks come out otherwise).
TEST_F(SimulatorBagTest, RawOusterPacketBagsGiveTheFruitsOfPointCloudBags) {
  const std::string points = SimulateTiny("1", {}, "sim_points");
  const std::string packets = SimulateTiny("1", {"lidar_packets=1"}, "sim_packets");
  ASSERT_FALSE(points.empty());
  ASSERT_FALSE(packets.empty());
  const json truth = ReadJson(points + "/ground_truth.json");
  const json& session = truth["sessions"][0];
  const json from_points = UploadSession(points, session, "points");
  const json from_packets = UploadSession(packets, session, "packets");
  ASSERT_TRUE(from_points.contains("stream")) << from_points.dump();
  ASSERT_TRUE(from_packets.contains("stream")) << from_packets.dump();
  EXPECT_EQ(from_packets["stream"]["scans"], from_points["stream"]["scans"]);
  EXPECT_EQ(from_packets["stream"]["points"], from_points["stream"]["points"]);
  EXPECT_TRUE(from_packets["stream"]["skipped"].empty()) << from_packets["stream"].dump();
  EXPECT_LT(from_packets["stream"]["message_bytes"].get<double>(),
            from_points["stream"]["message_bytes"].get<double>() / 2);
  const int a = from_points["fruit_count"], b = from_packets["fruit_count"];
  EXPECT_GT(a, 0);
  // The pipeline moves with millimetres: row 404's first session read 269 and 265 fruits, this
  // session 85 and 83 (BENCHMARK.md, "Raw Ouster packets"). 4 % of the count bounds that.
  EXPECT_LE(std::abs(a - b), std::max(1, (4 * a + 99) / 100))
      << a << " fruits from points, " << b << " from packets";

  // Fruit by fruit: the nearest fruit of the other export lies within 2 cm for 9 in 10 (81 of
  // 84 here: the millimetre differences move the pose correction and a few tracks).
  const auto fruits_of = [&](const std::string& orchard) {
    const std::string out = ScratchFile(orchard + "_export.json");
    const CliResult exported =
        RunCliAgainst(*server_, {"export", "--orchard", orchard, "--format", "json", "--out", out});
    EXPECT_EQ(exported.exit_code, 0) << Describe(exported);
    return ReadJson(out)["sessions"][0]["fruits"];
  };
  const json pf = fruits_of("points"), kf = fruits_of("packets");
  int close = 0;
  for (const json& f : kf) {
    double best = 1e9;
    for (const json& g : pf) {
      double d2 = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double d = f["position"][i].get<double>() - g["position"][i].get<double>();
        d2 += d * d;
      }
      best = std::min(best, std::sqrt(d2));
    }
    close += best < 0.02;
  }
  EXPECT_GE(close, static_cast<int>(kf.size()) * 9 / 10) << close << " of " << kf.size();
}

// A bag without an odometry topic (the public dataset's raw bags lack the Faster-LIO
// /Odometry): the job fails naming it and the way out; with odometry.source=lidar the built-in
// LiDAR odometry (turned by the bag's IMU) gives the poses, and the fruits are found.
TEST_F(SimulatorBagTest, BagsWithoutOdometryAreLocalizedByTheLidarOdometry) {
  const std::string out = SimulateTiny("1", {"odometry=0"}, "sim_no_odometry");
  ASSERT_FALSE(out.empty());
  const json truth = ReadJson(out + "/ground_truth.json");
  const json& session = truth["sessions"][0];
  const std::string bag = out + "/" + session["bags"][0].get<std::string>();

  const CliResult refused = RunCliAgainst(*server_, {"--json", "upload", bag, "--orchard", "topic",
                                                     "--date", session["date"], "--wait"});
  EXPECT_NE(refused.exit_code, 0) << Describe(refused);
  EXPECT_THAT(refused.out + refused.err, ::testing::HasSubstr("no poses"));
  EXPECT_THAT(refused.out + refused.err, ::testing::HasSubstr("odometry.source=lidar"));

  const json result = UploadSession(out, session, "lidar", {"odometry.source=lidar"});
  ASSERT_TRUE(result.contains("localization")) << result.dump();
  EXPECT_THAT(result["localization"]["lidar_odometry"].get<std::string>(),
              ::testing::HasSubstr("turned with the gyro"));
  EXPECT_EQ(result["stream"]["poses"], 0);

  const json report = EvalOrchard("lidar", out);
  ASSERT_EQ(report["sessions"].size(), 1u);
  ExpectTinySessionFound(report["sessions"][0]);
}

// The public dataset's raw bags as a whole: LiDAR and IMU as Ouster packets, no odometry. The
// IMU packets are decoded and turn the LiDAR odometry's prediction.
TEST_F(SimulatorBagTest, RawDatasetBagsOfPacketsWithoutOdometryAreLocalized) {
  const std::string out =
      SimulateTiny("1", {"odometry=0", "lidar_packets=1"}, "sim_raw_without_odometry");
  ASSERT_FALSE(out.empty());
  const json truth = ReadJson(out + "/ground_truth.json");
  const json result = UploadSession(out, truth["sessions"][0], "raw", {"odometry.source=lidar"});
  ASSERT_TRUE(result.contains("stream")) << result.dump();
  EXPECT_GT(result["stream"]["imu_samples"].get<int>(), 0) << result["stream"].dump();
  EXPECT_TRUE(result["stream"]["skipped"].empty()) << result["stream"].dump();
  const std::string report = result["localization"]["lidar_odometry"];
  // "N scans (M turned with the gyro)": every scan but the last waits for and gets its gyro.
  int scans = 0, turned = 0;
  ASSERT_EQ(std::sscanf(report.c_str(), "%d scans (%d turned", &scans, &turned), 2) << report;
  EXPECT_GT(scans, 10);
  EXPECT_GE(turned, scans - 1) << report;
  const json eval = EvalOrchard("raw", out);
  ASSERT_EQ(eval["sessions"].size(), 1u);
  ExpectTinySessionFound(eval["sessions"][0]);
}

// A layout imported as lat/lon is placed by the session's GPS fixes and aligned to its trunks:
// fruits carry the layout's tree ids, per tree as many as the truth has.
TEST_F(SimulatorBagTest, LatLonTreeLayoutIsPlacedByGps) {
  const std::string out = SimulateTiny("2", {"sessions=1"});
  ASSERT_FALSE(out.empty());
  const CliResult imported =
      RunCliAgainst(*server_, {"trees", "import", "--orchard", "geo", out + "/trees_latlon.csv"});
  ASSERT_EQ(imported.exit_code, 0) << Describe(imported);
  const json truth = ReadJson(out + "/ground_truth.json");
  ASSERT_EQ(truth["sessions"].size(), 1u);
  const json& session = truth["sessions"][0];
  const json result = UploadSession(out, session, "geo");
  EXPECT_EQ(result["localization"]["tree_source"], "imported+gps+aligned") << result.dump();
  // Every frame of the simulated session is usable; tracks the visibility rule drops are
  // counted as tracks, not as skipped frames.
  EXPECT_TRUE(result["localization"]["frames_skipped"].empty()) << result["localization"].dump();
  EXPECT_TRUE(result["localization"].contains("tracks_dropped_by_visibility"));
  // The session's median mask and whether the small-fruit rules applied, and the stems the pose
  // correction matched.
  EXPECT_GT(result["localization"]["median_mask_px"].get<double>(), 0.0);
  EXPECT_TRUE(result["localization"]["small_fruit_rules"].is_boolean());
  EXPECT_NE(result["localization"]["pose_correction"].get<std::string>().find("trunk landmarks"),
            std::string::npos)
      << result["localization"].dump();
  const json& georeference = result["georeference"];
  ASSERT_TRUE(georeference.contains("rms_m")) << georeference.dump();
  EXPECT_LT(georeference["rms_m"].get<double>(), 1.0);
  EXPECT_GE(georeference["inliers"].get<int>(), georeference["fixes"].get<int>() * 8 / 10);

  const std::string exported = ScratchFile("export.json");
  const CliResult exp = RunCliAgainst(
      *server_, {"export", "--orchard", "geo", "--format", "json", "--out", exported});
  ASSERT_EQ(exp.exit_code, 0) << Describe(exp);
  const json fruits = ReadJson(exported)["sessions"][0]["fruits"];
  ASSERT_GE(fruits.size(), 20u);
  std::set<std::string> trees_used;
  for (const json& f : fruits) {
    ASSERT_TRUE(f["tree"].is_string()) << f.dump();
    trees_used.insert(f["tree"].get<std::string>());
  }
  const int agree = FruitsOnTheirNearestTree(truth, session, fruits);
  EXPECT_EQ(trees_used.size(), truth["trees"].size());
  EXPECT_GE(agree, static_cast<int>(fruits.size()) * 9 / 10) << agree << " of " << fruits.size();

  // The session carries its georeference; GeoJSON puts every fruit within a canopy's reach of
  // its tree's lat/lon (the GPS error included).
  const CliResult listed =
      RunCliAgainst(*server_, {"--json", "sessions", "list", "--orchard", "geo"});
  ASSERT_EQ(listed.exit_code, 0) << Describe(listed);
  const json listed_session = json::parse(listed.out)["sessions"][0];
  ASSERT_TRUE(listed_session.contains("georeference")) << listed_session.dump();
  EXPECT_EQ(listed_session["georeference"]["fixes"], georeference["fixes"]);
  std::map<std::string, geometry::Geodetic> tree_latlon;
  std::ifstream latlon(out + "/trees_latlon.csv");
  std::string line;
  std::getline(latlon, line);
  while (std::getline(latlon, line)) {
    char id[32], row[32];
    double lat = 0, lon = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%31[^,],%31[^,],%lf,%lf", id, row, &lat, &lon), 4) << line;
    tree_latlon[id] = {lat, lon, 0.0};
  }
  const std::string geojson = ScratchFile("fruits.geojson");
  const CliResult geo = RunCliAgainst(
      *server_, {"export", "--orchard", "geo", "--format", "geojson", "--out", geojson});
  ASSERT_EQ(geo.exit_code, 0) << Describe(geo);
  const json features = ReadJson(geojson)["features"];
  ASSERT_EQ(features.size(), fruits.size());
  for (const json& f : features) {
    const std::string tree = f["properties"]["tree"];
    ASSERT_TRUE(tree_latlon.count(tree)) << tree;
    const geometry::LocalTangentPlane plane(tree_latlon[tree]);
    const json& c = f["geometry"]["coordinates"];
    const Eigen::Vector3d enu = plane.ToEnu({c[1].get<double>(), c[0].get<double>(), 0.0});
    EXPECT_LT(enu.head<2>().norm(), 1.5) << f.dump();
  }
}

// A calibration whose camera rotation is 0.8 deg off: the job's extrinsic check finds the turn
// back and localizes the session again with it, once stopping the first pass early and once at
// its end. The tiny session has fewer masks than the check's defaults ask for, so the test
// lowers its bars.
TEST_F(SimulatorBagTest, RotatedCalibrationIsFoundAndCorrected) {
  const std::string out = SimulateTiny("3", {"calib_rotation_error_deg=0.8"});
  ASSERT_FALSE(out.empty());
  const json truth = ReadJson(out + "/ground_truth.json");
  ASSERT_EQ(truth["sessions"].size(), 2u);
  const std::vector<std::string> params = {"extrinsic_check.min_masks=60",
                                           "extrinsic_check.min_z=2"};
  json first_turned;
  // 0.05 with 100 masks to judge: the first checkpoint past it (frame 25 of 66) has about 70, and
  // the check is tried again at the next one (frame 50, 140 masks).
  for (const std::string early_fraction : {"0.6", "0.05", "0"}) {
    SCOPED_TRACE("early_fraction " + early_fraction);
    std::string err;
    std::vector<std::string> case_params = {"extrinsic_check.min_z=2",
                                            "extrinsic_check.early_fraction=" + early_fraction};
    case_params.push_back(early_fraction == "0.05" ? "extrinsic_check.min_masks=100"
                                                   : "extrinsic_check.min_masks=60");
    const json result =
        UploadSession(out, truth["sessions"][0], "turned" + early_fraction, case_params, &err);
    if (first_turned.is_null()) first_turned = result;
    bool corrected = false, stopped_early = false;
    for (const json& w : result["warnings"]) {
      const std::string text = w.get<std::string>();
      corrected |= text.find("localized again with the camera turned") != std::string::npos;
      stopped_early |= text.find("the first pass's check: after ") != std::string::npos;
    }
    EXPECT_TRUE(corrected) << result["warnings"].dump() << result["localization"].dump();
    // `orchard upload --wait` tells the user.
    EXPECT_NE(err.find("orchard: warning: job "), std::string::npos) << err;
    EXPECT_NE(err.find("localized again with the camera turned"), std::string::npos) << err;
    EXPECT_EQ(stopped_early, early_fraction != "0") << result["warnings"].dump();
    if (early_fraction == "0.05") {
      // Past the first checkpoint (frame 25), where the check could not judge yet.
      const std::string text = result["warnings"][0].get<std::string>();
      const size_t at = text.find("the first pass's check: after ");
      ASSERT_NE(at, std::string::npos) << text;
      const double percent = std::atof(text.c_str() + at + 30);
      const double frames = result["localization"]["frames_received"].get<double>();
      EXPECT_GT(percent, 100.0 * 25.0 / frames + 1.0) << text;
    }
    // The simulator stated the camera turned by 0.8 deg; the turn back is (0.03, 0.65, 0.47).
    const json& p = result["parameters"];
    EXPECT_NEAR(p["rig.camera_turn_x_deg"].get<double>(), 0.03, 0.2) << p.dump();
    EXPECT_NEAR(p["rig.camera_turn_y_deg"].get<double>(), 0.65, 0.2) << p.dump();
    EXPECT_NEAR(p["rig.camera_turn_z_deg"].get<double>(), 0.47, 0.25) << p.dump();
    EXPECT_EQ(p["extrinsic_check.correct"], false);  // the second pass's parameters
    EXPECT_NE(result["localization"]["extrinsic_check"].get<std::string>().find("masks scored"),
              std::string::npos);
    EXPECT_TRUE(result["stage_seconds"].contains("corrected.stream")) << result.dump();
    EXPECT_TRUE(result["stage_seconds"].contains("corrected.stream.fuse")) << result.dump();
    // The first pass's sub-stages are there, also when it stopped at the early check, whose
    // search counts in its extrinsic check stage.
    EXPECT_TRUE(result["stage_seconds"].contains("stream.fuse")) << result.dump();
    ASSERT_TRUE(result["stage_seconds"].contains("stream.extrinsic_check")) << result.dump();
    EXPECT_GT(result["stage_seconds"]["stream.extrinsic_check"].get<double>(), 0.0);
    EXPECT_EQ(result["rig_extrinsic"]["turn_from"], "extrinsic check") << result.dump();
    EXPECT_EQ(result["rig_extrinsic"]["check"], "consistent") << result.dump();
  }

  // The next visit of the same rig starts from that turn: one pass, no correction.
  std::string err;
  const json next = UploadSession(out, truth["sessions"][1], "turned0.6", params, &err);
  EXPECT_FALSE(next["stage_seconds"].contains("corrected.stream")) << next.dump();
  EXPECT_TRUE(next["stage_seconds"].contains("stream.fuse")) << next.dump();
  EXPECT_NE(err.find("from the start: the orchard's latest turn for this stated"),
            std::string::npos)
      << err;
  EXPECT_EQ(err.find("localized again"), std::string::npos) << err;
  for (const char* axis : {"x", "y", "z"}) {
    const std::string key = absl::StrCat("rig.camera_turn_", axis, "_deg");
    EXPECT_EQ(next["parameters"][key], first_turned["parameters"][key]) << key;
  }
  EXPECT_EQ(next["parameters"]["extrinsic_check.correct"], true);
  EXPECT_EQ(next["rig_extrinsic"]["turn_from"].get<std::string>().rfind("job J", 0), 0u)
      << next.dump();

  // A re-calibrated rig (the stated extrinsic is right now) does not take the old turn.
  const std::string exact = SimulateTiny("3", {"sessions=1"}, "sim_exact");
  ASSERT_FALSE(exact.empty());
  const json exact_truth = ReadJson(exact + "/ground_truth.json");
  const json fixed = UploadSession(exact, exact_truth["sessions"][0], "turned0.6", params, &err);
  EXPECT_NE(err.find("was not reused: that session's stated LiDAR-camera extrinsic is not this"),
            std::string::npos)
      << err;
  EXPECT_EQ(err.find("localized again"), std::string::npos) << err;
  EXPECT_EQ(fixed["parameters"]["rig.camera_turn_x_deg"], 0.0) << fixed["parameters"].dump();
  EXPECT_EQ(fixed["rig_extrinsic"]["turn_from"], "none");
  EXPECT_EQ(fixed["rig_extrinsic"]["check"], "consistent") << fixed.dump();
}

// An x/y layout in the first session's frame: the first session uses it as is, the next one
// places it by the first session's and its own GPS, then aligns it to its trunks.
TEST_F(SimulatorBagTest, XyTreeLayoutOfTheFirstSessionIsPlacedByGpsInTheNext) {
  const std::string out = SimulateTiny("3");
  ASSERT_FALSE(out.empty());
  const CliResult imported =
      RunCliAgainst(*server_, {"trees", "import", "--orchard", "xy", out + "/trees.csv"});
  ASSERT_EQ(imported.exit_code, 0) << Describe(imported);
  const json truth = ReadJson(out + "/ground_truth.json");
  ASSERT_EQ(truth["sessions"].size(), 2u);
  const json first = UploadSession(out, truth["sessions"][0], "xy");
  EXPECT_EQ(first["localization"]["tree_source"], "imported");
  const json second = UploadSession(out, truth["sessions"][1], "xy");
  EXPECT_EQ(second["localization"]["tree_source"], "imported+gps+aligned") << second.dump();

  const std::string exported = ScratchFile("export.json");
  const CliResult exp =
      RunCliAgainst(*server_, {"export", "--orchard", "xy", "--format", "json", "--out", exported});
  ASSERT_EQ(exp.exit_code, 0) << Describe(exp);
  const json sessions = ReadJson(exported)["sessions"];
  ASSERT_EQ(sessions.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(k);
    const json& fruits = sessions[k]["fruits"];
    ASSERT_GE(fruits.size(), 20u);
    const int agree = FruitsOnTheirNearestTree(truth, truth["sessions"][k], fruits);
    EXPECT_GE(agree, static_cast<int>(fruits.size()) * 9 / 10) << agree << " of " << fruits.size();
  }
}

}  // namespace
}  // namespace orchard::integration
