#include "tracking/sphere_merge.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"

namespace orchard::tracking {
namespace {

struct Candidate {
  double distance;
  int a, b;
};

std::vector<Candidate> CandidatePairs(absl::Span<const Eigen::Vector3d> centers,
                                      absl::Span<const std::optional<double>> diameters,
                                      double fraction) {
  std::vector<int> order;
  double largest = 0.0;
  for (int i = 0; i < static_cast<int>(centers.size()); ++i) {
    if (!diameters[i] || !(*diameters[i] > 0.0)) continue;
    order.push_back(i);
    largest = std::max(largest, *diameters[i]);
  }
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return centers[a].x() < centers[b].x(); });
  std::vector<Candidate> pairs;
  const double reach = fraction * largest;
  for (size_t p = 0; p < order.size(); ++p) {
    const int a = order[p];
    for (size_t q = p + 1; q < order.size(); ++q) {
      const int b = order[q];
      if (centers[b].x() - centers[a].x() > reach) break;
      const double distance = (centers[a] - centers[b]).norm();
      if (distance < fraction * std::max(*diameters[a], *diameters[b])) {
        pairs.push_back({distance, std::min(a, b), std::max(a, b)});
      }
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Candidate& x, const Candidate& y) {
    return std::tie(x.distance, x.a, x.b) < std::tie(y.distance, y.a, y.b);
  });
  return pairs;
}

int Root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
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
    for (const Candidate& c : CandidatePairs(centers, diameters_m, options.max_distance_fraction)) {
      const int ra = Root(parent, c.a), rb = Root(parent, c.b);
      if (ra == rb) continue;
      if (!DisjointFrames(frames[ra], frames[rb])) {
        ++result.merges_blocked_by_frames;
        continue;
      }
      const int keep = std::min(ra, rb), gone = std::max(ra, rb);
      parent[gone] = keep;
      std::vector<int64_t> merged;
      std::merge(frames[keep].begin(), frames[keep].end(), frames[gone].begin(), frames[gone].end(),
                 std::back_inserter(merged));
      frames[keep] = std::move(merged);
      frames[gone].clear();
      ++result.merges;
    }
  }
  std::vector<int> group_of_root(n, -1);
  for (int i = 0; i < n; ++i) {
    const int root = Root(parent, i);
    if (group_of_root[root] < 0) {
      group_of_root[root] = static_cast<int>(result.groups.size());
      result.groups.emplace_back();
    }
    result.groups[group_of_root[root]].push_back(i);
  }
  return result;
}

Track MergeTracks(std::vector<Track> members) {
  Track merged;
  if (members.empty()) return merged;
  merged.id = members.front().id;
  for (Track& member : members) {
    merged.id = std::min(merged.id, member.id);
    for (fusion::Observation& o : member.observations) merged.observations.push_back(std::move(o));
  }
  std::stable_sort(
      merged.observations.begin(), merged.observations.end(),
      [](const fusion::Observation& x, const fusion::Observation& y) { return x.frame < y.frame; });
  return merged;
}

}  // namespace orchard::tracking
