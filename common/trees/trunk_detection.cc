#include "trees/trunk_detection.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <numeric>
#include <optional>
#include <utility>

#include "absl/strings/str_format.h"
#include "base/status_macros.h"
#include "trees/tree_layout.h"

namespace orchard::trees {
namespace {

using Cell = std::pair<int64_t, int64_t>;

double Percentile(std::vector<float>& values, double q) {
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(q * (values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

class GroundModel {
 public:
  GroundModel(const std::vector<Eigen::Vector3f>& points, const TrunkOptions& options)
      : cell_(options.ground_cell_m) {
    std::map<Cell, std::vector<float>> z_of;
    for (const Eigen::Vector3f& p : points) z_of[CellOf(p.x(), p.y())].push_back(p.z());
    std::vector<float> all;
    for (const auto& [cell, zs] : z_of) {
      std::vector<float> block = zs;
      for (int64_t dx = -1; dx <= 1 && static_cast<int>(zs.size()) < options.ground_min_points;
           ++dx) {
        for (int64_t dy = -1; dy <= 1; ++dy) {
          const auto it = z_of.find({cell.first + dx, cell.second + dy});
          if ((dx != 0 || dy != 0) && it != z_of.end()) {
            block.insert(block.end(), it->second.begin(), it->second.end());
          }
        }
      }
      if (static_cast<int>(block.size()) < options.ground_min_points) continue;
      const double z = Percentile(block, options.ground_percentile);
      ground_[cell] = z;
      all.push_back(static_cast<float>(z));
    }
    fallback_ = all.empty() ? 0.0 : Percentile(all, 0.5);
    // Under a canopy the ground can be hidden: a cell's low percentile is then a leaf or a
    // trunk, decimetres up. A cell more than ground_max_step_m above the median of the cells
    // around it takes that median.
    const int64_t reach = options.ground_smooth_cells;
    std::map<Cell, double> smoothed = ground_;
    for (auto& [cell, z] : smoothed) {
      std::vector<float> around;
      for (int64_t dx = -reach; dx <= reach; ++dx) {
        for (int64_t dy = -reach; dy <= reach; ++dy) {
          const auto it = ground_.find({cell.first + dx, cell.second + dy});
          if (it != ground_.end()) around.push_back(static_cast<float>(it->second));
        }
      }
      const double median = around.empty() ? z : Percentile(around, 0.5);
      if (z > median + options.ground_max_step_m) z = median;
    }
    ground_ = std::move(smoothed);
  }

  double At(double x, double y) const {
    const auto it = ground_.find(CellOf(x, y));
    return it == ground_.end() ? fallback_ : it->second;
  }
  double median() const { return fallback_; }

 private:
  Cell CellOf(double x, double y) const {
    return {static_cast<int64_t>(std::floor(x / cell_)),
            static_cast<int64_t>(std::floor(y / cell_))};
  }

  double cell_;
  std::map<Cell, double> ground_;
  double fallback_ = 0.0;
};

// Algebraic (Kasa) circle fit in x-y: centre and radius, or nullopt when degenerate.
std::optional<std::pair<Eigen::Vector2d, double>> FitCircle(
    const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 3) return std::nullopt;
  Eigen::MatrixXd a(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    a.row(i) << points[i].x(), points[i].y(), 1.0;
    b[i] = -(points[i].squaredNorm());
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d center(-0.5 * s[0], -0.5 * s[1]);
  const double r2 = center.squaredNorm() - s[2];
  if (!s.allFinite() || r2 <= 0.0) return std::nullopt;
  return std::make_pair(center, std::sqrt(r2));
}

// Marks candidates off their row's tree lattice (see TrunkOptions::lattice_posts). The lattice
// (spacing and phase) is fitted to the candidates the canopy cue keeps (`tree_like`) only:
// posts stand at half a spacing, so with few trees the gaps of all candidates would give half
// the spacing and every post would fit.
void MarkOffLattice(std::vector<DetectedTrunk>& candidates, const std::vector<bool>& tree_like,
                    const TrunkOptions& options) {
  std::vector<Eigen::Vector3d> positions;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (tree_like[i]) positions.push_back(candidates[i].position);
  }
  if (positions.size() < 3) return;
  const Eigen::Vector2d along = AlongRowDirection(positions);
  const Eigen::Vector2d across(-along.y(), along.x());
  std::vector<size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  auto across_of = [&](size_t i) { return across.dot(candidates[i].position.head<2>()); };
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return across_of(a) < across_of(b); });
  std::vector<std::vector<size_t>> rows(1);
  for (size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && across_of(order[k]) - across_of(order[k - 1]) > options.row_gap_m) {
      rows.emplace_back();
    }
    rows.back().push_back(order[k]);
  }
  for (const std::vector<size_t>& row : rows) {
    std::vector<double> s;  // along-row coordinates of the row's tree-like candidates
    for (const size_t i : row) {
      if (tree_like[i]) s.push_back(along.dot(candidates[i].position.head<2>()));
    }
    if (row.size() < 4 || s.size() < 3) continue;
    std::sort(s.begin(), s.end());
    std::vector<float> gaps;
    for (size_t k = 1; k < s.size(); ++k) gaps.push_back(static_cast<float>(s[k] - s[k - 1]));
    double spacing = Percentile(gaps, 0.5);
    if (!(spacing > 1e-3)) continue;
    // s ~ phase + n * spacing with integer n: a least-squares refit absorbs a spacing a little
    // off the median gap (which would otherwise add up along a long row).
    double phase = s.front();
    for (int iteration = 0; iteration < 3; ++iteration) {
      double sn = 0, snn = 0, ss = 0, sns = 0, count = 0;
      for (const double v : s) {
        const double n = std::round((v - phase) / spacing);
        if (std::abs(v - phase - n * spacing) > options.lattice_tolerance * spacing) continue;
        sn += n, snn += n * n, ss += v, sns += n * v, count += 1;
      }
      const double det = count * snn - sn * sn;
      if (count < 3 || std::abs(det) < 1e-9) break;
      const double b = (count * sns - sn * ss) / det;
      if (!(b > 1e-3)) break;
      phase = (ss - b * sn) / count;
      spacing = b;
    }
    for (const size_t i : row) {
      const double v = along.dot(candidates[i].position.head<2>());
      candidates[i].off_lattice =
          std::abs(std::remainder(v - phase, spacing)) > options.lattice_tolerance * spacing;
    }
  }
}

// Candidates closer than merge_distance_m are one stem (two arcs of a trunk seen from both
// sides of the row, offset by odometry drift): the point-weighted mean, the larger radius.
std::vector<DetectedTrunk> MergeClose(std::vector<DetectedTrunk> candidates, double distance) {
  std::vector<DetectedTrunk> out;
  std::sort(candidates.begin(), candidates.end(),
            [](const DetectedTrunk& a, const DetectedTrunk& b) { return a.points > b.points; });
  std::vector<bool> used(candidates.size(), false);
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (used[i]) continue;
    DetectedTrunk merged = candidates[i];
    Eigen::Vector3d sum = candidates[i].position * candidates[i].points;
    for (size_t j = i + 1; j < candidates.size(); ++j) {
      if (used[j] ||
          (candidates[j].position - candidates[i].position).head<2>().norm() > distance) {
        continue;
      }
      used[j] = true;
      sum += candidates[j].position * candidates[j].points;
      merged.points += candidates[j].points;
      merged.radius_m = std::max(merged.radius_m, candidates[j].radius_m);
    }
    merged.position = sum / merged.points;
    out.push_back(merged);
  }
  return out;
}

}  // namespace

absl::Status TrunkOptions::Validate() const {
  if (!(ground_cell_m > 0.0) || !(ground_percentile >= 0.0 && ground_percentile <= 1.0) ||
      ground_min_points < 1 || ground_smooth_cells < 0 || !(ground_max_step_m > 0.0)) {
    return absl::InvalidArgumentError("invalid ground options");
  }
  if (!(slice_min_m < slice_max_m)) {
    return absl::InvalidArgumentError("need slice_min_m < slice_max_m");
  }
  if (!(cluster_tolerance_m > 0.0) || min_cluster_points < 3 ||
      max_cluster_points < min_cluster_points) {
    return absl::InvalidArgumentError("invalid cluster options");
  }
  if (!(min_radius_m > 0.0 && min_radius_m < max_radius_m) || !(max_extent_m > 0.0) ||
      !(min_height_fraction >= 0.0 && min_height_fraction <= 1.0)) {
    return absl::InvalidArgumentError("invalid trunk shape options");
  }
  if (!(canopy_band_min_m < canopy_band_max_m) ||
      !(canopy_inner_radius_m >= 0.0 && canopy_inner_radius_m < canopy_radius_m) ||
      !(post_canopy_ratio >= 0.0) || min_canopy_points < 0 ||
      !(lattice_tolerance > 0.0 && lattice_tolerance < 0.5) || !(row_gap_m > 0.0) ||
      !(merge_distance_m >= 0.0)) {
    return absl::InvalidArgumentError("invalid post classification options");
  }
  return absl::OkStatus();
}

absl::StatusOr<TrunkDetection> DetectTrunks(const std::vector<Eigen::Vector3f>& map_points,
                                            const TrunkOptions& options) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  TrunkDetection detection;
  std::vector<Eigen::Vector3f> points;
  points.reserve(map_points.size());
  for (const Eigen::Vector3f& p : map_points) {
    if (p.allFinite()) points.push_back(p);
  }
  if (points.empty()) return detection;
  const GroundModel ground(points, options);
  detection.ground_z_median = ground.median();

  pcl::PointCloud<pcl::PointXYZ>::Ptr slice(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<double> slice_height;
  std::vector<Eigen::Vector3f> band;  // points in the canopy band
  for (const Eigen::Vector3f& p : points) {
    const double h = p.z() - ground.At(p.x(), p.y());
    if (h >= options.slice_min_m && h <= options.slice_max_m) {
      slice->push_back(pcl::PointXYZ(p.x(), p.y(), 0.0f));
      slice_height.push_back(h);
    }
    if (h >= options.canopy_band_min_m && h <= options.canopy_band_max_m) band.push_back(p);
  }
  detection.slice_points = static_cast<int>(slice->size());
  if (slice->empty()) return detection;

  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(slice);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(options.cluster_tolerance_m);
  extraction.setMinClusterSize(options.min_cluster_points);
  extraction.setMaxClusterSize(options.max_cluster_points);
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(slice);
  extraction.extract(clusters);
  detection.clusters = static_cast<int>(clusters.size());

  std::vector<DetectedTrunk> candidates;
  const double slice_height_m = options.slice_max_m - options.slice_min_m;
  for (const pcl::PointIndices& cluster : clusters) {
    std::vector<Eigen::Vector2d> xy;
    double h_min = 1e9, h_max = -1e9;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const int i : cluster.indices) {
      xy.emplace_back((*slice)[i].x, (*slice)[i].y);
      centroid += xy.back();
      h_min = std::min(h_min, slice_height[i]);
      h_max = std::max(h_max, slice_height[i]);
    }
    centroid /= static_cast<double>(xy.size());
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (const Eigen::Vector2d& p : xy) scatter += (p - centroid) * (p - centroid).transpose();
    const Eigen::Vector2d axis =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter).eigenvectors().col(1);
    double lo = 1e9, hi = -1e9;
    for (const Eigen::Vector2d& p : xy) {
      lo = std::min(lo, axis.dot(p));
      hi = std::max(hi, axis.dot(p));
    }
    const double extent = hi - lo;
    Eigen::Vector2d center = centroid;
    double radius = 0.5 * extent;
    if (const auto circle = FitCircle(xy);
        circle && circle->second >= options.min_radius_m &&
        circle->second <= options.max_radius_m &&
        (circle->first - centroid).norm() <= options.max_radius_m) {
      center = circle->first;
      radius = circle->second;
    }
    const bool vertical = h_max - h_min >= options.min_height_fraction * slice_height_m;
    std::string reason;
    if (!vertical) {
      reason = absl::StrFormat("not vertical (%.2f of %.2f m)", h_max - h_min, slice_height_m);
    } else if (extent > options.max_extent_m) {
      reason = absl::StrFormat("too wide (%.2f m)", extent);
    } else if (radius < options.min_radius_m || radius > options.max_radius_m) {
      reason = absl::StrFormat("radius %.3f m", radius);
    }
    if (!reason.empty()) {
      ++detection.rejected_clusters;
      detection.rejected.push_back({centroid, static_cast<int>(xy.size()), reason});
      continue;
    }
    DetectedTrunk trunk;
    trunk.position = Eigen::Vector3d(center.x(), center.y(), 0.0);
    trunk.radius_m = radius;
    trunk.points = static_cast<int>(xy.size());
    candidates.push_back(trunk);
  }
  candidates = MergeClose(std::move(candidates), options.merge_distance_m);
  for (DetectedTrunk& t : candidates) {
    const Eigen::Vector2d center = t.position.head<2>();
    t.position.z() = ground.At(center.x(), center.y());
    for (const Eigen::Vector3f& p : band) {
      const double d = (p.head<2>().cast<double>() - center).norm();
      t.canopy_points += d >= options.canopy_inner_radius_m && d <= options.canopy_radius_m;
    }
  }

  std::vector<float> canopy;
  for (const DetectedTrunk& t : candidates) canopy.push_back(static_cast<float>(t.canopy_points));
  const double median = canopy.empty() ? 0.0 : Percentile(canopy, 0.5);
  std::vector<bool> tree_like;
  for (const DetectedTrunk& t : candidates) {
    tree_like.push_back(t.canopy_points >= options.post_canopy_ratio * median &&
                        t.canopy_points >= options.min_canopy_points);
  }
  if (options.classify_posts && options.lattice_posts) {
    MarkOffLattice(candidates, tree_like, options);
  }
  for (size_t i = 0; i < candidates.size(); ++i) {
    DetectedTrunk& t = candidates[i];
    t.is_post = options.classify_posts && (t.off_lattice || !tree_like[i]);
    (t.is_post ? detection.posts : detection.trunks).push_back(t);
  }
  return detection;
}

}  // namespace orchard::trees
