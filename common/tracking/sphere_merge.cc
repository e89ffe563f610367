#include "tracking/sphere_merge.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"
#include "tracking/merge_groups.h"

namespace orchard::tracking {
namespace {

// Sized tracks whose centres are nearer than `fraction` x the larger diameter.
std::vector<MergeCandidate> CandidatePairs(absl::Span<const Eigen::Vector3d> centers,
                                           absl::Span<const std::optional<double>> diameters,
                                           double fraction) {
  std::vector<int> sized;
  double largest = 0.0;
  for (int i = 0; i < static_cast<int>(centers.size()); ++i) {
    if (!diameters[i] || !(*diameters[i] > 0.0)) continue;
    sized.push_back(i);
    largest = std::max(largest, *diameters[i]);
  }
  return NearPairs(centers, std::move(sized), fraction * largest, [&](int a, int b, double d) {
    return d < fraction * std::max(*diameters[a], *diameters[b]);
  });
}

}  // namespace

absl::Status SphereMergeOptions::Validate() const {
  if (!(max_distance_fraction >= 0.0 && max_distance_fraction <= 1.0)) {
    return absl::InvalidArgumentError("sphere merge max_distance_fraction must be in [0, 1]");
  }
  return absl::OkStatus();
}

absl::StatusOr<SphereMergeResult> GroupOverlappingFruits(
    absl::Span<const Track> tracks, absl::Span<const Eigen::Vector3d> centers,
    absl::Span<const std::optional<double>> diameters_m, const SphereMergeOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (centers.size() != tracks.size() || diameters_m.size() != tracks.size()) {
    return absl::InvalidArgumentError(absl::StrCat("sphere merge: ", tracks.size(), " tracks, ",
                                                   centers.size(), " centres, ", diameters_m.size(),
                                                   " diameters"));
  }
  const int n = static_cast<int>(tracks.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int64_t>> frames(n);
  for (int i = 0; i < n; ++i) frames[i] = FrameSet(tracks[i]);

  SphereMergeResult result;
  if (options.max_distance_fraction > 0.0) {
    for (const MergeCandidate& c :
         CandidatePairs(centers, diameters_m, options.max_distance_fraction)) {
      const int ra = MergeRoot(parent, c.a), rb = MergeRoot(parent, c.b);
      if (ra == rb) continue;
      if (!DisjointFrames(frames[ra], frames[rb])) {
        ++result.merges_blocked_by_frames;
        continue;
      }
      JoinRoots(parent, frames, ra, rb);
      ++result.merges;
    }
  }
  result.groups = MergeGroups(parent);
  return result;
}

}  // namespace orchard::tracking
