#include "trees/layout_alignment.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace orchard::trees {
namespace {

struct Matching {
  std::vector<int> trunk;
  int count = 0;
  double rms = 0.0;
};

Matching Match(const std::vector<Eigen::Vector2d>& layout,
               const std::vector<Eigen::Vector2d>& trunks, const Eigen::Isometry2d& transform,
               double gate) {
  Matching m;
  m.trunk.assign(layout.size(), -1);
  double sum = 0.0;
  for (size_t i = 0; i < layout.size(); ++i) {
    const Eigen::Vector2d p = transform * layout[i];
    double best = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < trunks.size(); ++j) {
      const double d2 = (trunks[j] - p).squaredNorm();
      if (d2 < best) {
        best = d2;
        m.trunk[i] = static_cast<int>(j);
      }
    }
    if (best > gate * gate) {
      m.trunk[i] = -1;
      continue;
    }
    sum += best;
    ++m.count;
  }
  m.rms = m.count ? std::sqrt(sum / m.count) : 0.0;
  return m;
}

// Least-squares rigid transform taking the matched layout points onto their trunks.
Eigen::Isometry2d Kabsch(const std::vector<Eigen::Vector2d>& layout,
                         const std::vector<Eigen::Vector2d>& trunks, const Matching& m) {
  Eigen::Vector2d mean_a = Eigen::Vector2d::Zero(), mean_b = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < layout.size(); ++i) {
    if (m.trunk[i] < 0) continue;
    mean_a += layout[i];
    mean_b += trunks[m.trunk[i]];
  }
  mean_a /= m.count;
  mean_b /= m.count;
  double sxx = 0.0, sxy = 0.0;
  for (size_t i = 0; i < layout.size(); ++i) {
    if (m.trunk[i] < 0) continue;
    const Eigen::Vector2d a = layout[i] - mean_a, b = trunks[m.trunk[i]] - mean_b;
    sxx += a.dot(b);
    sxy += a.x() * b.y() - a.y() * b.x();
  }
  const double yaw = std::atan2(sxy, sxx);
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  t.translation() = mean_b - t.linear() * mean_a;
  return t;
}

}  // namespace

absl::Status AlignOptions::Validate() const {
  if (!(gate_m > 0.0) || max_iterations < 1 || !(convergence_m > 0.0) || min_matches < 2) {
    return absl::InvalidArgumentError(
        "need gate_m > 0, max_iterations >= 1, convergence_m > 0, min_matches >= 2");
  }
  return absl::OkStatus();
}

absl::StatusOr<LayoutAlignment> AlignLayoutToTrunks(const std::vector<TreeLayoutEntry>& layout,
                                                    const std::vector<Eigen::Vector3d>& trunks,
                                                    const AlignOptions& options) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  std::vector<Eigen::Vector2d> a, b;
  for (const TreeLayoutEntry& t : layout) a.push_back(t.position.head<2>());
  for (const Eigen::Vector3d& t : trunks) b.push_back(t.head<2>());
  for (const auto& p : a) {
    if (!p.allFinite()) return absl::InvalidArgumentError("layout positions must be finite");
  }
  for (const auto& p : b) {
    if (!p.allFinite()) return absl::InvalidArgumentError("trunk positions must be finite");
  }
  double range = 1.0;
  for (const auto& p : a) range = std::max(range, p.norm());

  LayoutAlignment result;
  Eigen::Isometry2d transform = Eigen::Isometry2d::Identity();
  Matching m = Match(a, b, transform, options.gate_m);
  for (int it = 0; it < options.max_iterations; ++it) {
    if (m.count < options.min_matches) break;
    const Eigen::Isometry2d next = Kabsch(a, b, m);
    const Eigen::Isometry2d change = next * transform.inverse();
    const double yaw_change = std::abs(std::atan2(change.linear()(1, 0), change.linear()(0, 0)));
    transform = next;
    result.iterations = it + 1;
    m = Match(a, b, transform, options.gate_m);
    if (change.translation().norm() + yaw_change * range < options.convergence_m) {
      result.converged = true;
      break;
    }
  }
  if (m.count < options.min_matches) {
    return absl::FailedPreconditionError(
        absl::StrCat("layout alignment matched ", m.count, " trees within ", options.gate_m, " m"));
  }
  result.transform = transform;
  result.x = transform.translation().x();
  result.y = transform.translation().y();
  result.yaw = std::atan2(transform.linear()(1, 0), transform.linear()(0, 0));
  result.matched_trunk = m.trunk;
  result.matches = m.count;
  result.rms_m = m.rms;
  for (const TreeLayoutEntry& t : layout) {
    TreeLayoutEntry moved = t;
    moved.position.head<2>() = transform * t.position.head<2>();
    result.aligned.push_back(moved);
  }
  return result;
}

}  // namespace orchard::trees
