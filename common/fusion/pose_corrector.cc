#include "fusion/pose_corrector.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace orchard::fusion {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// 21 bits per axis (±1M voxels), offset so that negative indices pack.
uint64_t PackKey(int64_t ix, int64_t iy, int64_t iz) {
  constexpr int64_t kOffset = int64_t{1} << 20;
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  return ((static_cast<uint64_t>(ix + kOffset) & kMask) << 42) |
         ((static_cast<uint64_t>(iy + kOffset) & kMask) << 21) |
         (static_cast<uint64_t>(iz + kOffset) & kMask);
}

uint64_t KeyOf(const Eigen::Vector3f& p, float inv_size) {
  return PackKey(static_cast<int64_t>(std::floor(p.x() * inv_size)),
                 static_cast<int64_t>(std::floor(p.y() * inv_size)),
                 static_cast<int64_t>(std::floor(p.z() * inv_size)));
}

// Exponential map of se(3) with rotation first: (omega, v), applied on the left.
geometry::Pose ExpSe3(const Vector6d& xi) {
  geometry::Pose out = geometry::Pose::Identity();
  const Eigen::Vector3d omega = xi.head<3>();
  const double angle = omega.norm();
  if (angle > 1e-12) out.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
  out.translation() = xi.tail<3>();
  return out;
}

double RotationAngle(const geometry::Pose& pose) {
  return Eigen::AngleAxisd(pose.linear()).angle();
}

}  // namespace

absl::Status PoseCorrectorOptions::Validate() const {
  auto positive = [](const char* name, double v) -> absl::Status {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return absl::InvalidArgumentError(absl::StrCat(name, " must be positive, got ", v));
    }
    return absl::OkStatus();
  };
  for (const auto& [name, v] : {std::pair<const char*, double>{"max_range_m", max_range_m},
                                {"scan_voxel_m", scan_voxel_m},
                                {"map_voxel_m", map_voxel_m},
                                {"min_std_m", min_std_m},
                                {"max_correspondence_m", max_correspondence_m},
                                {"kernel_sigma", kernel_sigma},
                                {"convergence_translation_m", convergence_translation_m},
                                {"convergence_rotation_rad", convergence_rotation_rad},
                                {"max_step_translation_m", max_step_translation_m},
                                {"max_step_rotation_rad", max_step_rotation_rad},
                                {"map_keep_radius_m", map_keep_radius_m},
                                {"deskew_step_s", deskew_step_s}}) {
    if (absl::Status s = positive(name, v); !s.ok()) return s;
  }
  if (!(prior_translation_m >= 0.0) || !(prior_rotation_rad >= 0.0) ||
      !(turn_prior_rotation_rad >= 0.0)) {
    return absl::InvalidArgumentError(
        "prior_translation_m, prior_rotation_rad and turn_prior_rotation_rad must be >= 0");
  }
  if (!(turn_window_s > 0.0) || !(turn_min_yaw_rad > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("turn_window_s and turn_min_yaw_rad must be positive, got ", turn_window_s,
                     ", ", turn_min_yaw_rad));
  }
  if (model < 0 || model > 2) {
    return absl::InvalidArgumentError(absl::StrCat("model must be 0, 1 or 2, got ", model));
  }
  if (absl::Status s = trunks.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("trunks.", s.message()));
  }
  if (!(min_range_m >= 0.0) || min_range_m >= max_range_m) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_range_m must be in [0, max_range_m), got ", min_range_m));
  }
  if (!(shape_ratio > 0.0 && shape_ratio < 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("shape_ratio must be in (0, 1), got ", shape_ratio));
  }
  if (max_registration_points < 10 || min_voxel_points < 3 || max_iterations < 1 ||
      min_correspondences < 6 || prune_every_scans < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_registration_points >= 10, min_voxel_points >= 3, max_iterations >= 1, "
                     "min_correspondences >= 6 and prune_every_scans >= 1 are required, got ",
                     max_registration_points, ", ", min_voxel_points, ", ", max_iterations, ", ",
                     min_correspondences, ", ", prune_every_scans));
  }
  return absl::OkStatus();
}

PoseCorrector::PoseCorrector(PoseCorrectorOptions options)
    : options_(options),
      inv_map_voxel_(static_cast<float>(1.0 / options.map_voxel_m)),
      landmarks_(options.trunks) {}

uint64_t PoseCorrector::MapKey(const Eigen::Vector3f& p) const { return KeyOf(p, inv_map_voxel_); }

void PoseCorrector::AddToMap(const std::vector<Eigen::Vector3f>& points) {
  for (const Eigen::Vector3f& pf : points) {
    Voxel& v = map_[MapKey(pf)];
    const Eigen::Vector3d p = pf.cast<double>();
    if (v.count == 0) v.origin = p;
    const Eigen::Vector3d d = p - v.origin;
    v.sum += d;
    v.sum_sq.noalias() += d * d.transpose();
    ++v.count;
  }
}

void PoseCorrector::UpdateCache(Voxel* v) const {
  // Recompute when the count grew by an eighth since the last time (the Gaussians settle).
  if (v->cached_count > 0 && v->count < v->cached_count + std::max(1, v->cached_count / 8)) return;
  const double n = v->count;
  const Eigen::Vector3d mean_rel = v->sum / n;
  const Eigen::Matrix3d cov = v->sum_sq / n - mean_rel * mean_rel.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  // Eigenvalues ascending: the spreads (std) along the three axes of the voxel's points.
  const Eigen::Vector3d spread = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const Eigen::Matrix3d axes = eig.eigenvectors();
  const double min_std = options_.min_std_m;
  const double ratio = options_.shape_ratio;
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  auto constrain = [&](const Eigen::Vector3d& n) {
    const double sigma = std::max(min_std, std::sqrt(std::max(0.0, n.dot(cov * n))));
    info += n * n.transpose() / (sigma * sigma);
  };
  v->shape = Shape::kNone;
  if (options_.model == 1) {
    if (spread[0] < ratio * spread[1]) {
      constrain(axes.col(0));
      v->shape = Shape::kPlane;
    }
  } else if (spread[1] < ratio * spread[2]) {
    // A line: a trunk or post (vertical) constrains both directions across it; a horizontal
    // line may be a ring of the LiDAR on the ground (its position across the ring is an
    // artefact of the beam spacing) or a wire: only the direction across it nearest to up.
    const Eigen::Vector3d e = axes.col(2);
    if (std::abs(e.z()) > 0.7) {
      if (options_.model != 2) {
        constrain(axes.col(0));
        constrain(axes.col(1));
      }
      v->shape = options_.model == 2 ? Shape::kNone : Shape::kVerticalLine;
    } else {
      const Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - e.z() * e;
      if (up.norm() > 1e-6) constrain(up.normalized());
      v->shape = Shape::kHorizontalLine;
    }
  } else if (spread[0] < ratio * spread[1]) {
    constrain(axes.col(0));  // a plane: its normal
    v->shape = Shape::kPlane;
  }
  // Else a blob (leaves): no constraint.
  v->mean = (v->origin + mean_rel).cast<float>();
  v->information = info.cast<float>();
  v->cached_count = v->count;
}

void PoseCorrector::Prune(const Eigen::Vector3d& center) {
  const double r2 = options_.map_keep_radius_m * options_.map_keep_radius_m;
  for (auto it = map_.begin(); it != map_.end();) {
    const Eigen::Vector3d m = it->second.origin;
    if ((m.head<2>() - center.head<2>()).squaredNorm() > r2) {
      map_.erase(it++);
    } else {
      ++it;
    }
  }
}

absl::StatusOr<PoseCorrector::ScanResult> PoseCorrector::AddScan(
    const LidarScan& scan, const Trajectory& odometry, const geometry::Pose& body_from_lidar) {
  if (absl::Status status = options_.Validate(); !status.ok()) return status;
  const bool timed = !scan.time_offset_s.empty();
  if (timed && scan.time_offset_s.size() != scan.points.size()) {
    return absl::InvalidArgumentError(absl::StrCat("scan at ", scan.stamp_s, " has ",
                                                   scan.points.size(), " points but ",
                                                   scan.time_offset_s.size(), " time offsets"));
  }
  float t_min = 0.0f;
  float t_max = 0.0f;
  if (timed) {
    const auto [lo, hi] = std::minmax_element(scan.time_offset_s.begin(), scan.time_offset_s.end());
    t_min = *lo;
    t_max = *hi;
  }
  const double start_s = scan.stamp_s + t_min;
  const double end_s = scan.stamp_s + t_max;
  if (odometry.empty() || start_s < odometry.first_stamp_s()) {
    return absl::OutOfRangeError(absl::StrCat("scan [", start_s, ", ", end_s,
                                              "] starts before the odometry (",
                                              odometry.first_stamp_s(), ")"));
  }
  if (end_s > odometry.latest_stamp_s()) {
    return absl::UnavailableError(
        absl::StrCat("scan ends at ", end_s, ", odometry only to ", odometry.latest_stamp_s()));
  }
  if (!corrections_.empty() && 0.5 * (start_s + end_s) <= corrections_.latest_stamp_s()) {
    return absl::InvalidArgumentError(absl::StrCat("scan at ", scan.stamp_s,
                                                   " is not after the previous one (",
                                                   corrections_.latest_stamp_s(), ")"));
  }
  const auto clock_start = std::chrono::steady_clock::now();
  ScanResult result;
  result.stamp_s = 0.5 * (start_s + end_s);
  ++stats_.scans;
  if (!options_.enabled) {
    latest_corrected_s_ = result.stamp_s;
    return result;
  }

  const geometry::Pose previous = corrections_.empty()
                                      ? geometry::Pose::Identity()
                                      : corrections_.samples().back().map_from_body;

  // Deskew with the odometry and the previous correction, range-crop, downsample.
  const int steps = std::max(1, static_cast<int>(std::ceil((static_cast<double>(t_max) - t_min) /
                                                           options_.deskew_step_s)));
  std::vector<Eigen::Matrix<float, 3, 4>> table(steps);
  for (int k = 0; k < steps; ++k) {
    const double t =
        std::min(t_min + (k + 0.5) * options_.deskew_step_s, static_cast<double>(t_max));
    table[k] = (previous * odometry.AtClamped(scan.stamp_s + t) * body_from_lidar)
                   .matrix()
                   .topRows<3>()
                   .cast<float>();
  }
  const float min_r2 = static_cast<float>(options_.min_range_m * options_.min_range_m);
  const float max_r2 = static_cast<float>(options_.max_range_m * options_.max_range_m);
  const float inv_step = static_cast<float>(1.0 / options_.deskew_step_s);
  const float inv_scan_voxel = static_cast<float>(1.0 / options_.scan_voxel_m);
  struct Accumulator {
    Eigen::Vector3f sum;
    int count;
  };
  const bool use_trunks = options_.trunks.enabled;
  const float trunk_r2 =
      static_cast<float>(options_.trunks.max_range_m * options_.trunks.max_range_m);
  std::vector<Eigen::Vector3f> near;
  std::vector<Accumulator> cells;
  absl::flat_hash_map<uint64_t, uint32_t> cell_index;
  cell_index.reserve(scan.points.size() / 2);
  cells.reserve(scan.points.size() / 2);
  for (size_t i = 0; i < scan.points.size(); ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    const float r2 = p.squaredNorm();
    if (r2 < min_r2 || r2 > max_r2) continue;
    const float t = timed ? scan.time_offset_s[i] : 0.0f;
    const int k = std::clamp(static_cast<int>((t - t_min) * inv_step), 0, steps - 1);
    const Eigen::Vector3f q = table[k].leftCols<3>() * p + table[k].col(3);
    if (use_trunks && r2 <= trunk_r2) near.push_back(q);
    const auto [it, inserted] =
        cell_index.try_emplace(KeyOf(q, inv_scan_voxel), static_cast<uint32_t>(cells.size()));
    if (inserted) {
      cells.push_back({q, 1});
    } else {
      cells[it->second].sum += q;
      ++cells[it->second].count;
    }
  }
  std::vector<Eigen::Vector3f> points(cells.size());
  for (size_t i = 0; i < cells.size(); ++i) points[i] = cells[i].sum / cells[i].count;

  // Stems in the scan, and those matching a landmark of earlier scans.
  std::vector<TrunkObservation> stems;
  std::vector<int> stem_match;
  if (use_trunks) {
    stems = ExtractTrunks(near, table[steps / 2].col(3).cast<double>(), options_.trunks);
    std::vector<Eigen::Vector2d> centers;
    for (const TrunkObservation& o : stems) centers.push_back(o.center.head<2>());
    stem_match = landmarks_.Associate(centers, /*include_young=*/false);
    result.trunks = static_cast<int>(stems.size());
    stats_.trunk_observations += result.trunks;
  }
  std::vector<Eigen::Matrix2d> stem_information(stems.size(), Eigen::Matrix2d::Zero());
  for (size_t k = 0; k < stems.size(); ++k) {
    if (stem_match[k] < 0) continue;
    const double floor2 = options_.trunks.min_sigma_m * options_.trunks.min_sigma_m;
    stem_information[k] = (stems[k].covariance + floor2 * Eigen::Matrix2d::Identity()).inverse();
    ++result.trunk_matches;
  }
  stats_.trunk_matches += result.trunk_matches;

  // Register: a correction `delta` (map frame, on the left) of the deskewed scan.
  geometry::Pose delta = geometry::Pose::Identity();
  if (!map_.empty() && !points.empty()) {
    ++stats_.registrations;
    // The ground (most of a scan, constraining only z, roll and pitch) takes at most
    // max_ground_share of the registration points; the rest (trunks, posts, canopy, wires)
    // fixes x, y and yaw. Ground: within ground_band_m above a low percentile of z.
    std::vector<float> heights(points.size());
    for (size_t i = 0; i < points.size(); ++i) heights[i] = points[i].z();
    const size_t low = points.size() / 20;
    std::nth_element(heights.begin(), heights.begin() + low, heights.end());
    const float ground_top = heights[low] + static_cast<float>(options_.ground_band_m);
    std::vector<Eigen::Vector3f> ground, above;
    ground.reserve(points.size());
    above.reserve(points.size());
    for (const Eigen::Vector3f& p : points) (p.z() < ground_top ? ground : above).push_back(p);
    const size_t budget = options_.max_registration_points;
    const size_t ground_budget = std::max<size_t>(
        budget - std::min(above.size(), budget),
        static_cast<size_t>(options_.max_ground_share * static_cast<double>(budget)));
    const size_t above_budget = budget - std::min(ground_budget, budget);
    std::vector<Eigen::Vector3f> reg;
    reg.reserve(budget + 2);
    auto take = [&reg](const std::vector<Eigen::Vector3f>& from, size_t count) {
      if (count == 0 || from.empty()) return;
      const double step = std::max(1.0, static_cast<double>(from.size()) / count);
      for (double i = 0.0; i < static_cast<double>(from.size()); i += step) {
        reg.push_back(from[static_cast<size_t>(i)]);
      }
    };
    take(ground, ground_budget);
    take(above, above_budget);
    if (!stems.empty()) {
      // Stems take part by their centres (below), not by the half of their surface in view.
      const float r2 = static_cast<float>(options_.trunks.exclusion_radius_m *
                                          options_.trunks.exclusion_radius_m);
      reg.erase(std::remove_if(
                    reg.begin(), reg.end(),
                    [&](const Eigen::Vector3f& p) {
                      for (const TrunkObservation& o : stems) {
                        if ((p.head<2>() - o.center.head<2>().cast<float>()).squaredNorm() < r2) {
                          return true;
                        }
                      }
                      return false;
                    }),
                reg.end());
    }
    result.points = static_cast<int>(reg.size());
    const float max_corr2 =
        static_cast<float>(options_.max_correspondence_m * options_.max_correspondence_m);
    const float inv_kernel2 =
        static_cast<float>(1.0 / (options_.kernel_sigma * options_.kernel_sigma));
    Vector6d prior_information = Vector6d::Zero();
    double rotation_sigma = options_.prior_rotation_rad;
    if (options_.turn_prior_rotation_rad > 0.0) {
      const double turned = std::abs(geometry::WrapAngle(
          geometry::YawOf(odometry.AtClamped(result.stamp_s)) -
          geometry::YawOf(odometry.AtClamped(result.stamp_s - options_.turn_window_s))));
      if (turned > options_.turn_min_yaw_rad) rotation_sigma = options_.turn_prior_rotation_rad;
    }
    if (rotation_sigma > 0.0) {
      prior_information.head<3>().setConstant(1.0 / (rotation_sigma * rotation_sigma));
    }
    if (options_.prior_translation_m > 0.0) {
      prior_information.tail<3>().setConstant(
          1.0 / (options_.prior_translation_m * options_.prior_translation_m));
    }
    for (int iteration = 0; iteration < options_.max_iterations; ++iteration) {
      const Eigen::Matrix3f rotation = delta.linear().cast<float>();
      const Eigen::Vector3f translation = delta.translation().cast<float>();
      Eigen::Matrix<float, 6, 6> h = Eigen::Matrix<float, 6, 6>::Zero();
      Eigen::Matrix<float, 6, 1> g = Eigen::Matrix<float, 6, 1>::Zero();
      int matched = 0;
      // Accumulate in blocks of float sums, flushed into doubles (precision over many points).
      Matrix6d h_total = Matrix6d::Zero();
      Vector6d g_total = Vector6d::Zero();
      int in_block = 0;
      for (const Eigen::Vector3f& p : reg) {
        const Eigen::Vector3f q = rotation * p + translation;
        auto it = map_.find(MapKey(q));
        if (it == map_.end() || it->second.count < options_.min_voxel_points) continue;
        Voxel& v = it->second;
        UpdateCache(&v);
        if (v.shape == Shape::kNone) continue;
        const Eigen::Vector3f r = q - v.mean;
        if (r.squaredNorm() > max_corr2) continue;
        const Eigen::Vector3f info_r = v.information * r;
        const float m2 = r.dot(info_r);
        const float denom = 1.0f + m2 * inv_kernel2;
        const float w = 1.0f / (denom * denom);
        // J = [-[q]x, I]; J^T info J and J^T info r.
        Eigen::Matrix<float, 3, 6> j;
        j << 0.0f, q.z(), -q.y(), 1.0f, 0.0f, 0.0f,  //
            -q.z(), 0.0f, q.x(), 0.0f, 1.0f, 0.0f,   //
            q.y(), -q.x(), 0.0f, 0.0f, 0.0f, 1.0f;
        const Eigen::Matrix<float, 3, 6> info_j = v.information * j;
        h.noalias() += w * j.transpose() * info_j;
        g.noalias() += w * j.transpose() * info_r;
        ++matched;
        if (++in_block == 256) {
          h_total += h.cast<double>();
          g_total += g.cast<double>();
          h.setZero();
          g.setZero();
          in_block = 0;
        }
      }
      h_total += h.cast<double>();
      g_total += g.cast<double>();
      // Stem centres onto their landmarks (horizontal), with the same kernel.
      for (size_t k = 0; k < stems.size(); ++k) {
        if (stem_match[k] < 0) continue;
        const Eigen::Vector3d q = delta * stems[k].center;
        const Eigen::Vector2d r = q.head<2>() - landmarks_.landmarks()[stem_match[k]].center;
        const Eigen::Matrix2d& info = stem_information[k];
        const double m2 = r.dot(info * r);
        const double denom = 1.0 + m2 * inv_kernel2;
        const double w = 1.0 / (denom * denom);
        Eigen::Matrix<double, 2, 6> j;
        j << 0.0, q.z(), -q.y(), 1.0, 0.0, 0.0,  //
            -q.z(), 0.0, q.x(), 0.0, 1.0, 0.0;
        h_total.noalias() += w * j.transpose() * info * j;
        g_total.noalias() += w * j.transpose() * (info * r);
      }
      result.correspondences = matched;
      result.iterations = iteration + 1;
      if (matched < options_.min_correspondences) break;
      // A little damping keeps degenerate directions (a long row seen from one side) at the
      // initial guess.
      h_total.diagonal().array() += 1e-6 * h_total.diagonal().maxCoeff() + 1e-9;
      if (prior_information.any()) {
        // Residual of the prior: the step so far, [rotation vector, translation].
        const Eigen::AngleAxisd rotation_step(delta.linear());
        Vector6d step;
        step.head<3>() = rotation_step.angle() * rotation_step.axis();
        step.tail<3>() = delta.translation();
        h_total.diagonal() += prior_information;
        g_total += prior_information.cwiseProduct(step);
      }
      const Vector6d xi = -h_total.ldlt().solve(g_total);
      if (!xi.allFinite()) break;
      delta = ExpSe3(xi) * delta;
      if (xi.tail<3>().norm() < options_.convergence_translation_m &&
          xi.head<3>().norm() < options_.convergence_rotation_rad) {
        result.converged = true;
        break;
      }
    }
    result.step_m = delta.translation().norm();
    stats_.max_step_m = std::max(stats_.max_step_m, result.step_m);
    const double n = static_cast<double>(stats_.registrations);
    stats_.mean_fitness +=
        (static_cast<double>(result.correspondences) / std::max(1, result.points) -
         stats_.mean_fitness) /
        n;
    stats_.mean_iterations += (result.iterations - stats_.mean_iterations) / n;
    if (result.correspondences < options_.min_correspondences ||
        result.step_m > options_.max_step_translation_m ||
        RotationAngle(delta) > options_.max_step_rotation_rad || !delta.matrix().allFinite()) {
      result.rejected = true;
      ++stats_.registrations_rejected;
      delta = geometry::Pose::Identity();
    } else if (result.converged) {
      ++stats_.registrations_converged;
    }
  }

  // Into the map, corrected.
  const Eigen::Matrix3f rotation = delta.linear().cast<float>();
  const Eigen::Vector3f translation = delta.translation().cast<float>();
  for (Eigen::Vector3f& p : points) p = rotation * p + translation;
  AddToMap(points);
  last_scan_ = std::move(points);
  if (use_trunks && !stems.empty()) {
    std::vector<Eigen::Vector3d> centers;
    std::vector<Eigen::Vector2d> centers_xy;
    for (const TrunkObservation& o : stems) {
      centers.push_back(delta * o.center);
      centers_xy.push_back(centers.back().head<2>());
    }
    landmarks_.Update(centers, landmarks_.Associate(centers_xy, /*include_young=*/true));
    stats_.trunk_landmarks = landmarks_.landmarks().size();
  }

  geometry::Pose correction = delta * previous;
  correction.linear() = Eigen::Quaterniond(correction.linear()).normalized().toRotationMatrix();
  result.map_from_odom = correction;
  if (absl::Status s = corrections_.Add({result.stamp_s, correction}); !s.ok()) return s;
  latest_corrected_s_ = result.stamp_s;
  stats_.max_correction_m = std::max(stats_.max_correction_m, correction.translation().norm());
  stats_.max_correction_yaw_rad =
      std::max(stats_.max_correction_yaw_rad, std::abs(geometry::YawOf(correction)));
  if (stats_.scans % options_.prune_every_scans == 0) {
    const Eigen::Vector3d here = (correction * odometry.AtClamped(result.stamp_s)).translation();
    Prune(here);
    landmarks_.Prune(here, options_.map_keep_radius_m);
  }
  stats_.map_voxels = map_.size();
  result.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - clock_start)
          .count();
  stats_.total_ms += result.ms;
  return result;
}

geometry::Pose PoseCorrector::MapFromOdom(double t) const {
  if (!options_.enabled) return geometry::Pose::Identity();
  return corrections_.AtClamped(t);
}

absl::StatusOr<geometry::Pose> PoseCorrector::Corrected(const Trajectory& odometry,
                                                        double t) const {
  absl::StatusOr<geometry::Pose> pose = odometry.At(t);
  if (!pose.ok()) return pose.status();
  return MapFromOdom(t) * *pose;
}

Trajectory PoseCorrector::CorrectedTrajectory(const Trajectory& odometry) const {
  Trajectory out;
  // Cannot fail: `out` is empty and the odometry is in time order.
  AppendCorrected(odometry, &out).IgnoreError();
  return out;
}

absl::Status PoseCorrector::AppendCorrected(const Trajectory& odometry, Trajectory* out) const {
  const double until = options_.enabled ? latest_corrected_s_ : odometry.latest_stamp_s();
  const double after = out->empty() ? -1e300 : out->latest_stamp_s();
  for (const PoseSample& s : odometry.samples()) {
    if (s.stamp_s <= after) continue;
    if (s.stamp_s > until) break;
    if (absl::Status st = out->Add({s.stamp_s, MapFromOdom(s.stamp_s) * s.map_from_body});
        !st.ok()) {
      return st;
    }
  }
  return absl::OkStatus();
}

std::vector<Eigen::Vector3f> PoseCorrector::MapPoints() const {
  std::vector<Eigen::Vector3f> out;
  out.reserve(map_.size());
  for (const auto& [key, v] : map_) {
    if (v.count < options_.min_voxel_points) continue;
    out.push_back((v.origin + v.sum / v.count).cast<float>());
  }
  return out;
}

}  // namespace orchard::fusion
