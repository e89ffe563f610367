#include "tracking/merge_groups.h"

#include <algorithm>
#include <iterator>
#include <tuple>
#include <utility>

namespace orchard::tracking {

std::vector<MergeCandidate> NearPairs(absl::Span<const Eigen::Vector3d> centers,
                                      std::vector<int> members, double reach,
                                      const std::function<bool(int, int, double)>& accept) {
  std::sort(members.begin(), members.end(),
            [&](int a, int b) { return centers[a].x() < centers[b].x(); });
  std::vector<MergeCandidate> pairs;
  for (size_t p = 0; p < members.size(); ++p) {
    for (size_t q = p + 1; q < members.size(); ++q) {
      const int a = std::min(members[p], members[q]), b = std::max(members[p], members[q]);
      if (centers[members[q]].x() - centers[members[p]].x() > reach) break;
      const double distance = (centers[a] - centers[b]).norm();
      if (distance <= reach && accept(a, b, distance)) pairs.push_back({distance, a, b});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const MergeCandidate& x, const MergeCandidate& y) {
    return std::tie(x.distance, x.a, x.b) < std::tie(y.distance, y.a, y.b);
  });
  return pairs;
}

int MergeRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

int JoinRoots(std::vector<int>& parent, std::vector<std::vector<int64_t>>& frames, int ra, int rb) {
  const int keep = std::min(ra, rb), gone = std::max(ra, rb);
  parent[gone] = keep;
  std::vector<int64_t> merged;
  merged.reserve(frames[keep].size() + frames[gone].size());
  std::merge(frames[keep].begin(), frames[keep].end(), frames[gone].begin(), frames[gone].end(),
             std::back_inserter(merged));
  frames[keep] = std::move(merged);
  frames[gone].clear();
  return keep;
}

std::vector<std::vector<int>> MergeGroups(std::vector<int>& parent) {
  const int n = static_cast<int>(parent.size());
  std::vector<std::vector<int>> groups;
  std::vector<int> group_of_root(n, -1);
  for (int i = 0; i < n; ++i) {
    const int root = MergeRoot(parent, i);
    if (group_of_root[root] < 0) {
      group_of_root[root] = static_cast<int>(groups.size());
      groups.emplace_back();
    }
    groups[group_of_root[root]].push_back(i);
  }
  return groups;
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
