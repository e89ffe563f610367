#include "fusion/trunk_landmarks.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"

namespace orchard::fusion {
namespace {

uint64_t CellKey(int64_t ix, int64_t iy) {
  constexpr int64_t kOffset = int64_t{1} << 31;
  return (static_cast<uint64_t>(ix + kOffset) << 32) |
         (static_cast<uint64_t>(iy + kOffset) & 0xffffffffu);
}

int64_t CellIndex(double v, double size) { return static_cast<int64_t>(std::floor(v / size)); }

// Lowest point per ground cell; sparse cells take the median of the others.
class GroundGrid {
 public:
  GroundGrid(const std::vector<Eigen::Vector3f>& points, const TrunkLandmarkOptions& options)
      : cell_(options.ground_cell_m) {
    struct Cell {
      float min_z = std::numeric_limits<float>::max();
      int count = 0;
    };
    absl::flat_hash_map<uint64_t, Cell> cells;
    for (const Eigen::Vector3f& p : points) {
      Cell& c = cells[CellKey(CellIndex(p.x(), cell_), CellIndex(p.y(), cell_))];
      c.min_z = std::min(c.min_z, p.z());
      ++c.count;
    }
    std::vector<float> lows;
    for (const auto& [key, c] : cells) {
      if (c.count >= options.ground_min_points) {
        ground_[key] = c.min_z;
        lows.push_back(c.min_z);
      }
    }
    if (!lows.empty()) {
      std::nth_element(lows.begin(), lows.begin() + lows.size() / 2, lows.end());
      fallback_ = lows[lows.size() / 2];
    }
  }
  float At(const Eigen::Vector3f& p) const {
    auto it = ground_.find(CellKey(CellIndex(p.x(), cell_), CellIndex(p.y(), cell_)));
    return it == ground_.end() ? fallback_ : it->second;
  }
  bool empty() const { return ground_.empty(); }

 private:
  double cell_;
  absl::flat_hash_map<uint64_t, float> ground_;
  float fallback_ = 0.0f;
};

// 8-connected components of the occupied grid cells; each component's point indices.
std::vector<std::vector<int>> ClusterCells(const std::vector<Eigen::Vector3f>& points,
                                           double cell) {
  absl::flat_hash_map<uint64_t, std::vector<int>> cells;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    cells[CellKey(CellIndex(points[i].x(), cell), CellIndex(points[i].y(), cell))].push_back(i);
  }
  absl::flat_hash_map<uint64_t, bool> visited;
  std::vector<std::vector<int>> clusters;
  // Seeds in key order and members in point order: the same clusters, in the same order, in
  // every process (the map's iteration order is seeded per process).
  std::vector<uint64_t> seeds;
  seeds.reserve(cells.size());
  for (const auto& [key, unused] : cells) seeds.push_back(key);
  std::sort(seeds.begin(), seeds.end());
  for (const uint64_t seed : seeds) {
    if (visited[seed]) continue;
    visited[seed] = true;
    std::vector<uint64_t> stack = {seed};
    std::vector<int> members;
    while (!stack.empty()) {
      const uint64_t key = stack.back();
      stack.pop_back();
      const std::vector<int>& here = cells.at(key);
      members.insert(members.end(), here.begin(), here.end());
      const int64_t ix = static_cast<int64_t>(key >> 32) - (int64_t{1} << 31);
      const int64_t iy = static_cast<int64_t>(key & 0xffffffffu) - (int64_t{1} << 31);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          const uint64_t next = CellKey(ix + dx, iy + dy);
          if (!cells.contains(next) || visited[next]) continue;
          visited[next] = true;
          stack.push_back(next);
        }
      }
    }
    std::sort(members.begin(), members.end());
    clusters.push_back(std::move(members));
  }
  return clusters;
}

}  // namespace

absl::Status TrunkLandmarkOptions::Validate() const {
  for (const auto& [name, v] : {std::pair<const char*, double>{"max_range_m", max_range_m},
                                {"ground_cell_m", ground_cell_m},
                                {"cluster_cell_m", cluster_cell_m},
                                {"max_extent_m", max_extent_m},
                                {"max_radius_m", max_radius_m},
                                {"max_rms_m", max_rms_m},
                                {"association_gate_m", association_gate_m},
                                {"exclusion_radius_m", exclusion_radius_m},
                                {"min_sigma_m", min_sigma_m}}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return absl::InvalidArgumentError(absl::StrCat(name, " must be positive, got ", v));
    }
  }
  if (!(slice_min_m >= 0.0) || !(slice_max_m > slice_min_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat("need 0 <= slice_min_m < slice_max_m, got ", slice_min_m, ", ", slice_max_m));
  }
  if (!(min_radius_m >= 0.0) || !(max_radius_m > min_radius_m)) {
    return absl::InvalidArgumentError(absl::StrCat("need 0 <= min_radius_m < max_radius_m, got ",
                                                   min_radius_m, ", ", max_radius_m));
  }
  if (!(min_height_fraction >= 0.0 && min_height_fraction <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_height_fraction must be in [0, 1], got ", min_height_fraction));
  }
  if (!(ambiguity_ratio >= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("ambiguity_ratio must be >= 1, got ", ambiguity_ratio));
  }
  if (min_points < 5 || ground_min_points < 1 || min_landmark_observations < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "min_points >= 5, ground_min_points >= 1 and min_landmark_observations >= 1 are "
        "required, got ",
        min_points, ", ", ground_min_points, ", ", min_landmark_observations));
  }
  return absl::OkStatus();
}

CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points, int iterations) {
  CircleFit fit;
  const int n = static_cast<int>(points.size());
  if (n < 3) return fit;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) mean += p;
  mean /= n;
  // Kasa: x^2 + y^2 + D x + E y + F = 0 in least squares, on centred points.
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d q = points[i] - mean;
    a.row(i) << q.x(), q.y(), 1.0;
    b[i] = -q.squaredNorm();
  }
  const Eigen::Matrix3d ata = a.transpose() * a;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (lu.rank() < 3) return fit;
  const Eigen::Vector3d def = lu.solve(a.transpose() * b);
  Eigen::Vector2d c(-0.5 * def[0], -0.5 * def[1]);
  const double r2 = c.squaredNorm() - def[2];
  if (!(r2 > 0.0)) return fit;
  double r = std::sqrt(r2);
  // Gauss-Newton on d_i = |q_i - c| - r; the normal equations and the squared residuals at
  // (c, r).
  Eigen::Matrix3d jtj;
  Eigen::Vector3d jtr;
  auto linearize = [&]() {
    jtj.setZero();
    jtr.setZero();
    double sum_sq = 0.0;
    for (const Eigen::Vector2d& p : points) {
      const Eigen::Vector2d d = p - mean - c;
      const double len = d.norm();
      if (len < 1e-12) continue;
      const double res = len - r;
      const Eigen::Vector3d j(-d.x() / len, -d.y() / len, -1.0);
      jtj += j * j.transpose();
      jtr += j * res;
      sum_sq += res * res;
    }
    return sum_sq;
  };
  for (int it = 0; it < iterations; ++it) {
    linearize();
    const Eigen::Vector3d step = -jtj.ldlt().solve(jtr);
    if (!step.allFinite()) return fit;
    c += step.head<2>();
    r += step[2];
    if (step.norm() < 1e-9) break;
  }
  const double sum_sq = linearize();
  if (!(r > 0.0) || !std::isfinite(r)) return fit;
  Eigen::FullPivLU<Eigen::Matrix3d> jlu(jtj);
  if (jlu.rank() < 3) return fit;
  const double variance = n > 3 ? sum_sq / (n - 3) : sum_sq;
  fit.center = c + mean;
  fit.radius = r;
  fit.rms = std::sqrt(sum_sq / n);
  fit.center_covariance = variance * jlu.inverse().topLeftCorner<2, 2>();
  fit.ok = fit.center.allFinite() && fit.center_covariance.allFinite();
  return fit;
}

std::vector<TrunkObservation> ExtractTrunks(const std::vector<Eigen::Vector3f>& points,
                                            const Eigen::Vector3d& sensor,
                                            const TrunkLandmarkOptions& options) {
  std::vector<TrunkObservation> out;
  const float max_r2 = static_cast<float>(options.max_range_m * options.max_range_m);
  const Eigen::Vector2f s = sensor.head<2>().cast<float>();
  std::vector<Eigen::Vector3f> near;
  near.reserve(points.size() / 2);
  for (const Eigen::Vector3f& p : points) {
    if ((p.head<2>() - s).squaredNorm() <= max_r2) near.push_back(p);
  }
  const GroundGrid ground(near, options);
  if (ground.empty()) return out;
  std::vector<Eigen::Vector3f> slice;
  std::vector<float> height;
  for (const Eigen::Vector3f& p : near) {
    const float h = p.z() - ground.At(p);
    if (h >= options.slice_min_m && h <= options.slice_max_m) {
      slice.push_back(p);
      height.push_back(h);
    }
  }
  const double slice_height = options.slice_max_m - options.slice_min_m;
  for (const std::vector<int>& cluster : ClusterCells(slice, options.cluster_cell_m)) {
    if (static_cast<int>(cluster.size()) < options.min_points) continue;
    Eigen::Vector2f lo = slice[cluster[0]].head<2>(), hi = lo;
    float h_lo = height[cluster[0]], h_hi = h_lo;
    double z_sum = 0.0;
    std::vector<Eigen::Vector2d> xy;
    xy.reserve(cluster.size());
    for (const int i : cluster) {
      lo = lo.cwiseMin(slice[i].head<2>());
      hi = hi.cwiseMax(slice[i].head<2>());
      h_lo = std::min(h_lo, height[i]);
      h_hi = std::max(h_hi, height[i]);
      z_sum += slice[i].z();
      xy.push_back(slice[i].head<2>().cast<double>());
    }
    if ((hi - lo).maxCoeff() > options.max_extent_m) continue;
    if (h_hi - h_lo < options.min_height_fraction * slice_height) continue;
    const CircleFit fit = FitCircle(xy);
    if (!fit.ok || fit.radius < options.min_radius_m || fit.radius > options.max_radius_m ||
        fit.rms > options.max_rms_m) {
      continue;
    }
    TrunkObservation obs;
    obs.center = Eigen::Vector3d(fit.center.x(), fit.center.y(), z_sum / cluster.size());
    obs.covariance = fit.center_covariance;
    obs.radius = fit.radius;
    obs.points = static_cast<int>(cluster.size());
    out.push_back(obs);
  }
  return out;
}

std::vector<int> TrunkLandmarks::Associate(const std::vector<Eigen::Vector2d>& centers,
                                           bool include_young) const {
  std::vector<int> match(centers.size(), -1);
  for (size_t k = 0; k < centers.size(); ++k) {
    double best = std::numeric_limits<double>::max();
    double second = std::numeric_limits<double>::max();
    int best_index = -1;
    for (size_t i = 0; i < landmarks_.size(); ++i) {
      const double d = (landmarks_[i].center - centers[k]).norm();
      if (d < best) {
        second = best;
        best = d;
        best_index = static_cast<int>(i);
      } else if (d < second) {
        second = d;
      }
    }
    if (best_index < 0 || best > options_.association_gate_m) continue;
    if (second < options_.ambiguity_ratio * best) {
      match[k] = kAmbiguous;
      continue;
    }
    if (!include_young &&
        landmarks_[best_index].observations < options_.min_landmark_observations) {
      match[k] = kAmbiguous;
      continue;
    }
    match[k] = best_index;
  }
  return match;
}

void TrunkLandmarks::Update(const std::vector<Eigen::Vector3d>& centers,
                            const std::vector<int>& match) {
  for (size_t k = 0; k < centers.size(); ++k) {
    const int i = k < match.size() ? match[k] : kNone;
    if (i == kAmbiguous) continue;
    if (i < 0) {
      landmarks_.push_back({centers[k].head<2>(), centers[k].z(), 1});
      continue;
    }
    Landmark& l = landmarks_[i];
    ++l.observations;
    l.center += (centers[k].head<2>() - l.center) / l.observations;
    l.z += (centers[k].z() - l.z) / l.observations;
  }
}

void TrunkLandmarks::Prune(const Eigen::Vector3d& center, double radius_m) {
  const double r2 = radius_m * radius_m;
  landmarks_.erase(std::remove_if(landmarks_.begin(), landmarks_.end(),
                                  [&](const Landmark& l) {
                                    return (l.center - center.head<2>()).squaredNorm() > r2;
                                  }),
                   landmarks_.end());
}

}  // namespace orchard::fusion
