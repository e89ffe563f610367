#include "localize/tree_step.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/base/status_macros.h"
#include "trees/layout_alignment.h"
#include "trees/tree_assignment.h"
#include "trees/trunk_detection.h"

namespace orchard::localize {
namespace {

double MedianSpacing(const std::vector<trees::TreeLayoutEntry>& layout) {
  std::vector<double> nn;
  for (size_t i = 0; i < layout.size(); ++i) {
    double best = 1e9;
    for (size_t j = 0; j < layout.size(); ++j) {
      if (i == j) continue;
      best = std::min(best, (layout[i].position - layout[j].position).head<2>().norm());
    }
    if (best < 1e9) nn.push_back(best);
  }
  if (nn.empty()) return 1.0;
  std::nth_element(nn.begin(), nn.begin() + nn.size() / 2, nn.end());
  return nn[nn.size() / 2];
}

std::vector<trees::TreeLayoutEntry> Moved(const std::vector<trees::TreeLayoutEntry>& layout,
                                          const Eigen::Vector2d& pivot, double yaw,
                                          const Eigen::Vector2d& shift) {
  const Eigen::Rotation2Dd r(yaw);
  std::vector<trees::TreeLayoutEntry> out = layout;
  for (trees::TreeLayoutEntry& t : out) {
    const Eigen::Vector2d p = r * (t.position.head<2>() - pivot) + pivot + shift;
    t.position.head<2>() = p;
  }
  return out;
}

// Where the layout's alignment to the trunks starts from.
struct AlignStarts {
  bool from_centroids = true;  // the layout's centroid on the trunks' (else where it is)
  int max_shift_trees = 0;     // whole-tree shifts along the row
  double search_m = 0.0;       // and shifts of up to this along and across it (steps of 0.4 m)
  std::vector<double> yaws_deg = {0.0};
};

// ICP from identity locks on a neighbour tree when the layout is off by more than half a
// spacing (sessions start metres and up to ~15 deg apart): try whole-tree shifts along the row
// and yaws up to 20 deg,
// keep the fit with the most matched trees, then the smallest residual.
absl::StatusOr<trees::LayoutAlignment> AlignMultiStart(
    const std::vector<trees::TreeLayoutEntry>& layout, const std::vector<Eigen::Vector3d>& trunks,
    const trees::AlignOptions& options, const AlignStarts& starts) {
  std::vector<Eigen::Vector3d> positions;
  Eigen::Vector2d pivot = Eigen::Vector2d::Zero();
  for (const auto& t : layout) {
    positions.push_back(t.position);
    pivot += t.position.head<2>();
  }
  pivot /= static_cast<double>(layout.size());
  Eigen::Vector2d trunk_centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& t : trunks) trunk_centroid += t.head<2>();
  if (!trunks.empty()) trunk_centroid /= static_cast<double>(trunks.size());
  // Frames of two sessions differ by metres: start from the centroids on top of each other.
  const Eigen::Vector2d base = trunks.empty() || !starts.from_centroids
                                   ? Eigen::Vector2d(Eigen::Vector2d::Zero())
                                   : Eigen::Vector2d(trunk_centroid - pivot);
  const Eigen::Vector2d along = trees::AlongRowDirection(positions);
  const Eigen::Vector2d across(-along.y(), along.x());
  const double spacing = MedianSpacing(layout);
  std::vector<Eigen::Vector2d> offsets;
  const int steps = static_cast<int>(std::floor(starts.search_m / 0.4 + 1e-9));
  for (int k = -starts.max_shift_trees; k <= starts.max_shift_trees; ++k) {
    for (int a = -steps; a <= steps; ++a) {
      for (int c = -steps; c <= steps; ++c) {
        offsets.push_back(base + along * (k * spacing + 0.4 * a) + across * (0.4 * c));
      }
    }
  }
  std::optional<trees::LayoutAlignment> best;
  for (const Eigen::Vector2d& offset : offsets) {
    for (double yaw_deg : starts.yaws_deg) {
      const std::vector<trees::TreeLayoutEntry> start =
          Moved(layout, pivot, yaw_deg * M_PI / 180.0, offset);
      absl::StatusOr<trees::LayoutAlignment> fit =
          trees::AlignLayoutToTrunks(start, trunks, options);
      if (!fit.ok()) continue;
      if (!best || fit->matches > best->matches ||
          (fit->matches == best->matches && fit->rms_m < best->rms_m - 1e-4)) {
        best = std::move(*fit);
      }
    }
  }
  if (!best) return absl::NotFoundError("the layout matches no detected trunks");
  return *best;
}

// A lat/lon layout in the session's map, placed by the GPS georeference (x-y; z at the
// antenna's height, unused by the assignment).
TreeLayout PlacedByGps(const TreeLayout& layout, const geometry::Georeference& georeference) {
  TreeLayout placed;
  placed.in_session_frame = false;
  for (const GeodeticTree& t : layout.geodetic_trees) {
    geometry::Geodetic g = t.position;
    g.alt_m = georeference.plane.origin().alt_m;
    placed.trees.push_back({t.id, t.row, georeference.ToMap(g)});
  }
  return placed;
}

}  // namespace

absl::StatusOr<TreeStepResult> AssignFruitTrees(const LocalizeOptions& options,
                                                const std::vector<Eigen::Vector3f>& map_points,
                                                const TreeLayout& imported,
                                                const std::vector<Eigen::Vector3d>& positions,
                                                const Eigen::Vector2d& session_start,
                                                const geometry::Georeference* georeference,
                                                const std::string& georeference_note) {
  TreeStepResult r;
  r.fruit_tree.assign(positions.size(), "");
  std::vector<trees::TreeLayoutEntry> used;
  bool detected = false;
  const bool have_xy = !imported.trees.empty();
  const bool have_geodetic = !imported.geodetic_trees.empty();
  if (have_xy && imported.in_session_frame) {
    used = imported.trees;
    r.source = "imported";
  } else {
    if (have_geodetic && !georeference && !have_xy) {
      r.warnings.push_back(absl::StrCat(
          "the imported tree layout has only lat/lon positions and this session has no GPS "
          "georeference (",
          georeference_note, "); detected trunks are used"));
    }
    ORCHARD_ASSIGN_OR_RETURN(trees::TrunkDetection found,
                             trees::DetectTrunks(map_points, options.trees.trunks));
    r.trunks_detected = static_cast<int>(found.trunks.size());
    std::vector<Eigen::Vector3d> trunks;
    for (const trees::DetectedTrunk& t : found.trunks) trunks.push_back(t.position);
    auto try_align = [&](const std::vector<trees::TreeLayoutEntry>& start_layout,
                         const AlignStarts& starts, const std::string& source) {
      absl::StatusOr<trees::LayoutAlignment> aligned =
          AlignMultiStart(start_layout, trunks, options.trees.align, starts);
      if (aligned.ok() &&
          aligned->matches >= std::min<int>(options.trees.align.min_matches,
                                            static_cast<int>(start_layout.size()))) {
        used = aligned->aligned;
        r.source = source;
        r.warnings.push_back(absl::StrFormat(
            "imported layout aligned to %d of %d detected trunks (rms %.2f m, yaw %.1f deg)",
            aligned->matches, trunks.size(), aligned->rms_m, aligned->yaw * 180.0 / M_PI));
        return absl::OkStatus();
      }
      return aligned.ok() ? absl::NotFoundError("too few matches") : aligned.status();
    };
    // 1. Placed by this session's GPS (a lat/lon layout, or an x/y layout of a georeferenced
    //    first session), then aligned to the trunks near where the GPS puts it.
    std::optional<TreeLayout> placed;
    absl::Status gps_alignment = absl::OkStatus();
    if (have_geodetic && georeference) {
      placed = PlacedByGps(imported, *georeference);
      AlignStarts starts;
      starts.from_centroids = false;
      starts.search_m = options.trees.gps_search_m;
      starts.yaws_deg = {0.0, -2.0, 2.0, -4.0, 4.0};
      gps_alignment = try_align(placed->trees, starts, "imported+gps+aligned");
    }
    // 2. An x/y layout of another session, aligned from the centroids with whole-tree shifts and
    //    yaws up to 20 deg.
    absl::Status xy_alignment = absl::OkStatus();
    if (used.empty() && have_xy) {
      AlignStarts starts;
      starts.max_shift_trees = options.trees.max_shift_trees;
      starts.yaws_deg = {0.0, -5.0, 5.0, -10.0, 10.0, -15.0, 15.0, -20.0, 20.0};
      xy_alignment = try_align(imported.trees, starts, "imported+aligned");
    }
    // 3. Where the GPS alone puts it.
    if (used.empty() && placed) {
      used = placed->trees;
      r.source = "imported+gps";
      r.warnings.push_back(absl::StrFormat(
          "the tree layout could not be aligned to this session's trunks (%s); it is placed by "
          "GPS alone (fix rms %.2f m)",
          std::string(gps_alignment.message()), georeference->rms_m));
    }
    if (used.empty() && have_xy) {
      r.warnings.push_back(
          absl::StrCat("the imported tree layout could not be aligned to this session's trunks (",
                       xy_alignment.message(), "); detected trunks are used"));
    }
    if (used.empty() && !trunks.empty()) {
      trees::LayoutOptions lo = options.trees.layout;
      lo.numbering_origin = session_start;
      ORCHARD_ASSIGN_OR_RETURN(used, trees::LayoutFromTrunks(trunks, lo));
      r.source = "detected";
      detected = true;
    }
  }
  if (used.empty()) {
    r.source = "none";
    r.warnings.push_back("no tree layout and no trunks detected: fruits have no tree");
    return r;
  }
  ORCHARD_ASSIGN_OR_RETURN(std::vector<int> index,
                           trees::AssignTrees(positions, used, options.trees.assign));
  for (size_t i = 0; i < positions.size(); ++i) {
    if (index[i] != trees::kUnassigned) r.fruit_tree[i] = used[index[i]].id;
  }
  for (const trees::TreeLayoutEntry& t : used) {
    r.trees.push_back({t.id, t.row, t.position, detected});
  }
  return r;
}

}  // namespace orchard::localize
