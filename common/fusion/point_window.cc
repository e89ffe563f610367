#include "fusion/point_window.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace orchard::fusion {
namespace {

using Affine12 = std::array<float, 12>;  // row-major 3x4

Affine12 ToAffine12(const geometry::Pose& pose) {
  const Eigen::Matrix<double, 3, 4> m = pose.matrix().topRows<3>();
  Affine12 out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out[r * 4 + c] = static_cast<float>(m(r, c));
  }
  return out;
}

struct TimeSpan {
  float min = 0.0f;
  float max = 0.0f;
};

TimeSpan ScanTimeSpan(const LidarScan& scan) {
  if (scan.time_offset_s.empty()) return {};
  const auto [lo, hi] = std::minmax_element(scan.time_offset_s.begin(), scan.time_offset_s.end());
  return {*lo, *hi};
}

// One map_from_lidar per deskew step, each at the middle of its step (clamped to the scan).
std::vector<Affine12> DeskewTable(const Trajectory& trajectory,
                                  const geometry::Pose& body_from_lidar, double stamp_s,
                                  TimeSpan span, double step_s) {
  const double length = static_cast<double>(span.max) - span.min;
  const int steps = std::max(1, static_cast<int>(std::ceil(length / step_s)));
  std::vector<Affine12> table(steps);
  for (int k = 0; k < steps; ++k) {
    const double t = std::clamp(span.min + (k + 0.5) * step_s, static_cast<double>(span.min),
                                static_cast<double>(span.max));
    table[k] = ToAffine12(trajectory.AtClamped(stamp_s + t) * body_from_lidar);
  }
  return table;
}

void TransformPoints(const LidarScan& scan, const std::vector<Affine12>& table, TimeSpan span,
                     double step_s, PointCloud* out) {
  const size_t n = scan.points.size();
  out->resize(n);
  const bool timed = !scan.time_offset_s.empty();
  const float inv_step = static_cast<float>(1.0 / step_s);
  const int last = static_cast<int>(table.size()) - 1;
  for (size_t i = 0; i < n; ++i) {
    const float t = timed ? scan.time_offset_s[i] : 0.0f;
    const int k = std::clamp(static_cast<int>((t - span.min) * inv_step), 0, last);
    const Affine12& m = table[k];
    const Eigen::Vector3f& p = scan.points[i];
    out->x[i] = m[0] * p.x() + m[1] * p.y() + m[2] * p.z() + m[3];
    out->y[i] = m[4] * p.x() + m[5] * p.y() + m[6] * p.z() + m[7];
    out->z[i] = m[8] * p.x() + m[9] * p.y() + m[10] * p.z() + m[11];
    out->t[i] = t;
  }
}

}  // namespace

absl::Status PointWindowOptions::Validate() const {
  if (!(deskew_step_s > 0.0) || !std::isfinite(deskew_step_s)) {
    return absl::InvalidArgumentError(
        absl::StrCat("deskew_step_s must be positive, got ", deskew_step_s));
  }
  return absl::OkStatus();
}

PointWindow::PointWindow(PointWindowOptions options) : options_(options) {}

absl::StatusOr<PointCloudView> PointWindow::AddScan(const LidarScan& scan,
                                                    const Trajectory& trajectory,
                                                    const geometry::Pose& body_from_lidar) {
  if (absl::Status status = options_.Validate(); !status.ok()) return status;
  if (!scan.time_offset_s.empty() && scan.time_offset_s.size() != scan.points.size()) {
    return absl::InvalidArgumentError(absl::StrCat("scan at ", scan.stamp_s, " has ",
                                                   scan.points.size(), " points but ",
                                                   scan.time_offset_s.size(), " time offsets"));
  }
  const TimeSpan span = ScanTimeSpan(scan);
  const double start_s = scan.stamp_s + span.min;
  const double end_s = scan.stamp_s + span.max;
  if (trajectory.empty() || start_s < trajectory.first_stamp_s()) {
    return absl::OutOfRangeError(absl::StrCat("scan [", start_s, ", ", end_s,
                                              "] starts before the trajectory (",
                                              trajectory.first_stamp_s(), ")"));
  }
  if (end_s > trajectory.latest_stamp_s()) {
    return absl::UnavailableError(
        absl::StrCat("scan ends at ", end_s, ", trajectory only to ", trajectory.latest_stamp_s()));
  }

  Block block;
  block.stamp_s = scan.stamp_s;
  block.t_min = span.min;
  block.t_max = span.max;
  block.points.time_origin_s = scan.stamp_s;
  const std::vector<Affine12> table =
      DeskewTable(trajectory, body_from_lidar, scan.stamp_s, span, options_.deskew_step_s);
  TransformPoints(scan, table, span, options_.deskew_step_s, &block.points);

  num_points_ += block.points.size();
  blocks_.push_back(std::move(block));
  return blocks_.back().points.view();
}

PointCloud PointWindow::Gather(double t_center_s, double half_window_s) const {
  PointCloud out;
  Gather(t_center_s, half_window_s, &out);
  return out;
}

void PointWindow::Gather(double t_center_s, double half_window_s, PointCloud* out) const {
  out->clear();
  out->time_origin_s = t_center_s;
  const double lo = t_center_s - half_window_s;
  const double hi = t_center_s + half_window_s;
  for (const Block& block : blocks_) {
    const double block_lo = lo - block.stamp_s;
    const double block_hi = hi - block.stamp_s;
    if (block.t_max < block_lo || block.t_min > block_hi) continue;
    const auto shift = static_cast<float>(block.stamp_s - t_center_s);
    const PointCloud& p = block.points;
    const size_t base = out->size();
    if (block.t_min >= block_lo && block.t_max <= block_hi) {
      out->resize(base + p.size());
      std::copy(p.x.begin(), p.x.end(), out->x.begin() + base);
      std::copy(p.y.begin(), p.y.end(), out->y.begin() + base);
      std::copy(p.z.begin(), p.z.end(), out->z.begin() + base);
      for (size_t i = 0; i < p.size(); ++i) out->t[base + i] = p.t[i] + shift;
      continue;
    }
    for (size_t i = 0; i < p.size(); ++i) {
      const double t = p.t[i];
      if (t < block_lo || t > block_hi) continue;
      out->x.push_back(p.x[i]);
      out->y.push_back(p.y[i]);
      out->z.push_back(p.z[i]);
      out->t.push_back(p.t[i] + shift);
    }
  }
}

void PointWindow::DropBefore(double time_s) {
  for (auto it = blocks_.begin(); it != blocks_.end();) {
    if (it->stamp_s + it->t_max < time_s) {
      num_points_ -= it->points.size();
      it = blocks_.erase(it);
    } else {
      ++it;
    }
  }
}

double PointWindow::latest_time_s() const {
  double latest = 0.0;
  for (const Block& block : blocks_) latest = std::max(latest, block.stamp_s + block.t_max);
  return latest;
}

}  // namespace orchard::fusion
