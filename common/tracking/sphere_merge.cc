#include "tracking/sphere_merge.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"
#include "tracking/merge_groups.h"
#include "tracking/visibility_rule.h"

namespace orchard::tracking {
namespace {

// Sized tracks whose centres are nearer than `fraction` x the larger diameter, or than
// `median_fraction` x the larger of that diameter and `median_m`.
std::vector<MergeCandidate> CandidatePairs(absl::Span<const Eigen::Vector3d> centers,
                                           absl::Span<const std::optional<double>> diameters,
                                           double fraction, double median_fraction,
                                           double median_m) {
  std::vector<int> sized;
  double largest = 0.0;
  for (int i = 0; i < static_cast<int>(centers.size()); ++i) {
    if (!diameters[i] || !(*diameters[i] > 0.0)) continue;
    sized.push_back(i);
    largest = std::max(largest, *diameters[i]);
  }
  const double reach = std::max(fraction, median_fraction) * std::max(largest, median_m);
  return NearPairs(centers, std::move(sized), reach, [&](int a, int b, double d) {
    const double larger = std::max(*diameters[a], *diameters[b]);
    return d < fraction * larger || d < median_fraction * std::max(larger, median_m);
  });
}

// Whether, in most frames both tracks see, their two masks together span at most
// `max_span_m` at the masks' depth (frames without depth are left out).
bool CompactInSharedFrames(const Track& a, const Track& b, double focal_px, double max_span_m) {
  int compact = 0, wide = 0;
  size_t j = 0;
  for (const fusion::Observation& x : a.observations) {
    while (j < b.observations.size() && b.observations[j].frame < x.frame) ++j;
    for (size_t k = j; k < b.observations.size() && b.observations[k].frame == x.frame; ++k) {
      const fusion::Observation& y = b.observations[k];
      const double depth = std::max(x.depth_m, y.depth_m);
      if (!(depth > 0.0)) continue;
      const cv::Rect both = x.box | y.box;
      const double span_m = std::max(both.width, both.height) * depth / focal_px;
      ++(span_m <= max_span_m ? compact : wide);
    }
  }
  return compact > 0 && compact >= wide;
}

}  // namespace

absl::Status SphereMergeOptions::Validate() const {
  if (!(max_distance_fraction >= 0.0 && max_distance_fraction <= 1.0)) {
    return absl::InvalidArgumentError("sphere merge max_distance_fraction must be in [0, 1]");
  }
  if (!(max_shared_distance_fraction >= 0.0 && max_shared_distance_fraction <= 1.0)) {
    return absl::InvalidArgumentError(
        "sphere merge max_shared_distance_fraction must be in [0, 1]");
  }
  if (!(diameter_floor >= 0.0 && diameter_floor <= 1.0)) {
    return absl::InvalidArgumentError("sphere merge diameter_floor must be in [0, 1]");
  }
  if (!(one_sphere_reach_fraction >= 0.0 && one_sphere_reach_fraction <= 2.0)) {
    return absl::InvalidArgumentError("sphere merge one_sphere_reach_fraction must be in [0, 2]");
  }
  if (!(one_sphere_max_diameter_ratio > 0.0)) {
    return absl::InvalidArgumentError("sphere merge one_sphere_max_diameter_ratio must be > 0");
  }
  if (!(one_sphere_min_inlier_fraction >= 0.0 && one_sphere_min_inlier_fraction <= 1.0)) {
    return absl::InvalidArgumentError(
        "sphere merge one_sphere_min_inlier_fraction must be in [0, 1]");
  }
  if (!(one_sphere_max_rms_ratio > 0.0)) {
    return absl::InvalidArgumentError("sphere merge one_sphere_max_rms_ratio must be > 0");
  }
  if (!(max_shared_span_fraction > 0.0)) {
    return absl::InvalidArgumentError("sphere merge max_shared_span_fraction must be > 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<SphereMergeResult> GroupOverlappingFruits(
    absl::Span<const Track> tracks, absl::Span<const Eigen::Vector3d> centers,
    absl::Span<const std::optional<double>> diameters_m, double focal_px,
    const SphereMergeOptions& options, const OneSphereTest& one_sphere) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (!(focal_px > 0.0))
    return absl::InvalidArgumentError("sphere merge: focal length must be > 0");
  if (centers.size() != tracks.size() || diameters_m.size() != tracks.size()) {
    return absl::InvalidArgumentError(absl::StrCat("sphere merge: ", tracks.size(), " tracks, ",
                                                   centers.size(), " centres, ", diameters_m.size(),
                                                   " diameters"));
  }
  // With a floor, the rules below see the floored diameters.
  std::vector<std::optional<double>> floored;
  if (options.diameter_floor > 0.0) {
    std::vector<double> sized;
    for (const std::optional<double>& d : diameters_m) {
      if (d && *d > 0.0) sized.push_back(*d);
    }
    const double floor_m = DiameterFloor(std::move(sized), options.diameter_floor);
    floored.assign(diameters_m.begin(), diameters_m.end());
    for (std::optional<double>& d : floored) {
      if (d && *d > 0.0) d = std::max(*d, floor_m);
    }
    diameters_m = floored;
  }
  double median_m = 0.0;
  if (options.one_sphere_reach_fraction > 0.0 && one_sphere) {
    std::vector<double> sized;
    for (const std::optional<double>& d : diameters_m) {
      if (d && *d > 0.0) sized.push_back(*d);
    }
    median_m = DiameterFloor(std::move(sized), 1.0);
  }
  const double one_sphere_reach = median_m > 0.0 ? options.one_sphere_reach_fraction : 0.0;
  const int n = static_cast<int>(tracks.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int64_t>> frames(n);
  for (int i = 0; i < n; ++i) frames[i] = FrameSet(tracks[i]);

  SphereMergeResult result;
  const double reach =
      std::max(options.max_distance_fraction, options.max_shared_distance_fraction);
  if (reach > 0.0 || one_sphere_reach > 0.0) {
    for (const MergeCandidate& c :
         CandidatePairs(centers, diameters_m, reach, one_sphere_reach, median_m)) {
      const int ra = MergeRoot(parent, c.a), rb = MergeRoot(parent, c.b);
      if (ra == rb) continue;
      const double diameter = std::max(*diameters_m[c.a], *diameters_m[c.b]);
      const bool disjoint = DisjointFrames(frames[ra], frames[rb]);
      bool allowed = disjoint
                         ? c.distance < options.max_distance_fraction * diameter
                         : c.distance < options.max_shared_distance_fraction * diameter &&
                               CompactInSharedFrames(tracks[c.a], tracks[c.b], focal_px,
                                                     options.max_shared_span_fraction * diameter);
      if (!allowed && !disjoint && c.distance < one_sphere_reach * std::max(diameter, median_m) &&
          one_sphere(c.a, c.b, median_m)) {
        allowed = true;
        ++result.merges_by_one_sphere;
      }
      if (!allowed) {
        if (!disjoint && c.distance < options.max_distance_fraction * diameter) {
          ++result.merges_blocked_by_frames;
        }
        continue;
      }
      JoinRoots(parent, frames, ra, rb);
      ++result.merges;
      if (!disjoint) ++result.merges_with_shared_frames;
    }
  }
  result.groups = MergeGroups(parent);
  return result;
}

}  // namespace orchard::tracking
