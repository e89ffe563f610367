#include "trees/tree_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace orchard::trees {
namespace {

std::string Numbered(const std::string& prefix, int number, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%0*d", digits, number);
  return prefix + buffer;
}

}  // namespace

absl::Status LayoutOptions::Validate() const {
  if (!std::isfinite(row_gap_m) || row_gap_m <= 0.0) {
    return absl::InvalidArgumentError("row_gap_m must be > 0");
  }
  if (along_row_direction &&
      (!along_row_direction->allFinite() || along_row_direction->norm() < 1e-9)) {
    return absl::InvalidArgumentError("along_row_direction must be a finite non-zero vector");
  }
  if (!numbering_origin.allFinite()) {
    return absl::InvalidArgumentError("numbering_origin must be finite");
  }
  if (id_digits < 1 || id_digits > 9) return absl::InvalidArgumentError("id_digits in 1..9");
  return absl::OkStatus();
}

Eigen::Vector2d AlongRowDirection(const std::vector<Eigen::Vector3d>& trunks) {
  if (trunks.size() < 2) return Eigen::Vector2d::UnitX();
  // Axial mean: average (cos 2a, sin 2a) of each trunk's nearest-neighbour direction.
  Eigen::Vector2d doubled = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < trunks.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
    for (size_t j = 0; j < trunks.size(); ++j) {
      if (i == j) continue;
      const Eigen::Vector2d d = (trunks[j] - trunks[i]).head<2>();
      if (d.squaredNorm() < best && d.squaredNorm() > 1e-12) {
        best = d.squaredNorm();
        direction = d;
      }
    }
    const double angle = std::atan2(direction.y(), direction.x());
    doubled += Eigen::Vector2d(std::cos(2.0 * angle), std::sin(2.0 * angle));
  }
  const double angle = 0.5 * std::atan2(doubled.y(), doubled.x());
  return {std::cos(angle), std::sin(angle)};
}

absl::StatusOr<std::vector<TreeLayoutEntry>> LayoutFromTrunks(
    const std::vector<Eigen::Vector3d>& trunks, const LayoutOptions& options) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  for (const Eigen::Vector3d& t : trunks) {
    if (!t.allFinite()) return absl::InvalidArgumentError("trunk positions must be finite");
  }
  std::vector<TreeLayoutEntry> layout;
  if (trunks.empty()) return layout;
  Eigen::Vector2d along = options.along_row_direction ? options.along_row_direction->normalized()
                                                      : AlongRowDirection(trunks);
  Eigen::Vector2d across(-along.y(), along.x());

  size_t first = 0;
  for (size_t i = 1; i < trunks.size(); ++i) {
    if ((trunks[i].head<2>() - options.numbering_origin).squaredNorm() <
        (trunks[first].head<2>() - options.numbering_origin).squaredNorm()) {
      first = i;
    }
  }
  std::vector<double> s(trunks.size()), c(trunks.size());
  for (size_t i = 0; i < trunks.size(); ++i) {
    s[i] = along.dot(trunks[i].head<2>());
    c[i] = across.dot(trunks[i].head<2>());
  }
  const auto mean = [](const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  };
  if (!options.along_row_direction && s[first] > mean(s)) {
    for (double& v : s) v = -v;
  }
  if (c[first] > mean(c)) {
    for (double& v : c) v = -v;
  }

  std::vector<size_t> order(trunks.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return c[a] < c[b]; });
  std::vector<std::vector<size_t>> rows(1);
  for (size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && c[order[k]] - c[order[k - 1]] > options.row_gap_m) rows.emplace_back();
    rows.back().push_back(order[k]);
  }
  int number = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    std::sort(rows[r].begin(), rows[r].end(), [&](size_t a, size_t b) { return s[a] < s[b]; });
    for (const size_t i : rows[r]) {
      layout.push_back({Numbered(options.id_prefix, ++number, options.id_digits),
                        absl::StrCat(options.row_prefix, r + 1), trunks[i]});
    }
  }
  return layout;
}

}  // namespace orchard::trees
