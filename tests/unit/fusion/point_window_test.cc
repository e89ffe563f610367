#include "fusion/point_window.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fusion/scan_crop.h"
#include "geometry/pose_interpolation.h"

namespace orchard::fusion {
namespace {

constexpr double kBase = 1.72e9;  // bag-like stamps

// Walking at 1 m/s with a 0.5 rad/s turn and some sway.
geometry::Pose BodyAt(double t) {
  return geometry::MakePoseXyzRpy(
      Eigen::Vector3d(t, 0.2 * std::sin(2.0 * t), 1.2 + 0.05 * std::sin(6.0 * t)),
      0.1 * std::sin(3.0 * t), 0.05 * std::cos(2.5 * t), 0.5 * t);
}

struct Motion {
  Trajectory trajectory;
  std::vector<geometry::StampedPose> reference;
};

Motion MakeMotion(double duration_s) {
  Motion m;
  for (double t = 0.0; t <= duration_s + 1e-9; t += 0.1) {
    EXPECT_TRUE(m.trajectory.Add({kBase + t, BodyAt(t)}).ok());
    m.reference.push_back({kBase + t, BodyAt(t)});
  }
  return m;
}

LidarScan MakeScan(double stamp_s, int columns, int rows) {
  LidarScan scan;
  scan.stamp_s = stamp_s;
  for (int c = 0; c < columns; ++c) {
    const double azimuth = 2.0 * M_PI * c / columns;
    for (int r = 0; r < rows; ++r) {
      const double elevation = -0.7 + 1.4 * r / (rows - 1);
      const double range = 2.0 + 4.0 * ((c * 7 + r * 3) % 11) / 10.0;
      scan.points.emplace_back(range * std::cos(elevation) * std::cos(azimuth),
                               range * std::cos(elevation) * std::sin(azimuth),
                               range * std::sin(elevation));
      scan.time_offset_s.push_back(static_cast<float>(0.1 * c / columns));
    }
  }
  return scan;
}

double MaxDeskewError(const PointCloudView& view, const LidarScan& scan,
                      const std::vector<geometry::StampedPose>& reference,
                      const geometry::Pose& body_from_lidar) {
  double worst = 0.0;
  for (size_t i = 0; i < view.size; ++i) {
    const double t = scan.stamp_s + scan.time_offset_s[i];
    const Eigen::Vector3d expected =
        geometry::InterpolatePoseAt(reference, t) * body_from_lidar * scan.points[i].cast<double>();
    worst = std::max(worst, (Eigen::Vector3d(view.x[i], view.y[i], view.z[i]) - expected).norm());
    EXPECT_NEAR(view.time_origin_s + view.t[i], t, 1e-6);
  }
  return worst;
}

TEST(PointWindowTest, DeskewMatchesPerPointInterpolation) {
  const Motion motion = MakeMotion(1.0);
  const geometry::Pose body_from_lidar =
      geometry::MakePoseXyzRpy(Eigen::Vector3d(0.05, -0.02, 0.1), 0.0, 0.0, M_PI);
  const LidarScan scan = MakeScan(kBase + 0.33, 256, 16);

  PointWindowOptions fine;
  fine.deskew_step_s = 1e-5;
  PointWindow exact(fine);
  const auto exact_view = exact.AddScan(scan, motion.trajectory, body_from_lidar);
  ASSERT_TRUE(exact_view.ok()) << exact_view.status();
  EXPECT_LT(MaxDeskewError(*exact_view, scan, motion.reference, body_from_lidar), 4e-5);

  PointWindow chunked;
  const auto chunked_view = chunked.AddScan(scan, motion.trajectory, body_from_lidar);
  ASSERT_TRUE(chunked_view.ok());
  EXPECT_LT(MaxDeskewError(*chunked_view, scan, motion.reference, body_from_lidar), 1.5e-3);

  // Every point at the scan start instead: the error deskewing removes.
  LidarScan undeskewed = scan;
  undeskewed.time_offset_s.clear();
  PointWindow flat;
  const auto flat_view = flat.AddScan(undeskewed, motion.trajectory, body_from_lidar);
  ASSERT_TRUE(flat_view.ok());
  double worst = 0.0;
  for (size_t i = 0; i < flat_view->size; ++i) {
    const Eigen::Vector3d expected =
        geometry::InterpolatePoseAt(motion.reference, scan.stamp_s + scan.time_offset_s[i]) *
        body_from_lidar * scan.points[i].cast<double>();
    worst = std::max(
        worst,
        (Eigen::Vector3d(flat_view->x[i], flat_view->y[i], flat_view->z[i]) - expected).norm());
  }
  EXPECT_GT(worst, 0.1);
}

TEST(PointWindowTest, ReportsScansTheTrajectoryDoesNotCover) {
  const Motion motion = MakeMotion(1.0);
  PointWindow window;
  const geometry::Pose identity = geometry::Pose::Identity();
  EXPECT_EQ(
      window.AddScan(MakeScan(kBase + 0.95, 8, 2), motion.trajectory, identity).status().code(),
      absl::StatusCode::kUnavailable);
  EXPECT_EQ(
      window.AddScan(MakeScan(kBase - 0.05, 8, 2), motion.trajectory, identity).status().code(),
      absl::StatusCode::kOutOfRange);
  EXPECT_EQ(window.AddScan(MakeScan(kBase, 8, 2), Trajectory(), identity).status().code(),
            absl::StatusCode::kOutOfRange);
  LidarScan mismatched = MakeScan(kBase + 0.1, 8, 2);
  mismatched.time_offset_s.pop_back();
  EXPECT_EQ(window.AddScan(mismatched, motion.trajectory, identity).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(window.size(), 0u);
  EXPECT_TRUE(window.AddScan(MakeScan(kBase + 0.9, 8, 2), motion.trajectory, identity).ok());
}

// Scans every 0.1 s, ten points each 0.01 s apart; a point's x is its time.
LidarScan TimedScan(double stamp_s) {
  LidarScan scan;
  scan.stamp_s = stamp_s;
  for (int k = 0; k < 10; ++k) {
    const float offset = 0.01f * k;
    scan.points.emplace_back(static_cast<float>(stamp_s - kBase + offset), 0.0f, 0.0f);
    scan.time_offset_s.push_back(offset);
  }
  return scan;
}

TEST(PointWindowTest, GatherReturnsExactlyTheWindow) {
  Trajectory trajectory;
  ASSERT_TRUE(trajectory.Add({kBase, geometry::Pose::Identity()}).ok());
  ASSERT_TRUE(trajectory.Add({kBase + 10.0, geometry::Pose::Identity()}).ok());
  PointWindow window;
  std::vector<double> times;
  for (int i = 0; i < 50; ++i) {
    const LidarScan scan = TimedScan(kBase + 0.1 * i);
    ASSERT_TRUE(window.AddScan(scan, trajectory, geometry::Pose::Identity()).ok());
    for (float offset : scan.time_offset_s) times.push_back(scan.stamp_s + offset);
  }
  ASSERT_EQ(window.size(), 500u);

  auto expect_window = [&](double center, double half) {
    const PointCloud got = window.Gather(center, half);
    std::vector<double> expected;
    for (double t : times) {
      if (t >= center - half && t <= center + half) expected.push_back(t);
    }
    ASSERT_EQ(got.size(), expected.size()) << center;
    EXPECT_DOUBLE_EQ(got.time_origin_s, center);
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_NEAR(got.time_origin_s + got.t[i], expected[i], 1e-6);
      EXPECT_NEAR(got.x[i], expected[i] - kBase, 1e-5);
    }
  };
  expect_window(kBase + 2.003, 0.75);
  expect_window(kBase + 2.0071, 0.75);
  expect_window(kBase + 0.203, 0.75);                          // clipped by the first scan
  expect_window(kBase + 9.0, 0.75);                            // nothing
  ASSERT_EQ(window.Gather(kBase + 2.003, 0.75).size(), 150u);  // 1.26 .. 2.75

  window.DropBefore(kBase + 1.5);
  EXPECT_EQ(window.num_scans(), 35u);
  const PointCloud after = window.Gather(kBase + 2.003, 0.75);
  ASSERT_EQ(after.size(), 126u);  // 1.50 .. 2.75
  EXPECT_NEAR(after.time_origin_s + after.t.front(), kBase + 1.5, 1e-6);
  EXPECT_NEAR(window.latest_time_s(), kBase + 4.99, 1e-6);
}

TEST(PointWindowTest, StreamingMemoryIsBoundedByTheWindow) {
  Trajectory trajectory;
  PointWindow window;
  size_t most_scans = 0;
  for (int i = 0; i < 300; ++i) {
    const double stamp = kBase + 0.1 * i;
    ASSERT_TRUE(trajectory.Add({stamp + 0.1, geometry::Pose::Identity()}).ok());
    if (i == 0) continue;
    ASSERT_TRUE(window.AddScan(TimedScan(stamp), trajectory, geometry::Pose::Identity()).ok());
    const double image_time = stamp - 0.75;
    window.DropBefore(image_time - 0.75);
    trajectory.DropBefore(image_time - 0.75);
    most_scans = std::max(most_scans, window.num_scans());
  }
  EXPECT_LE(most_scans, 17u);
  EXPECT_LE(trajectory.size(), 18u);
}

}  // namespace
}  // namespace orchard::fusion

namespace orchard::fusion {
namespace {

TEST(ScanCropTest, DropsFarAndZeroReturnsKeepingTimesAligned) {
  LidarScan scan;
  scan.points = {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 9, 0),
                 Eigen::Vector3f(0, 0, 2)};
  scan.time_offset_s = {0.01f, 0.02f, 0.03f, 0.04f};
  CropRange(&scan, 8.0);
  ASSERT_EQ(scan.points.size(), 2u);
  EXPECT_EQ(scan.points[1], Eigen::Vector3f(0, 0, 2));
  EXPECT_EQ(scan.time_offset_s, (std::vector<float>{0.01f, 0.04f}));
}

}  // namespace
}  // namespace orchard::fusion
