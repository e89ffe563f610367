#pragma once

// The union-find under the distance merges (sphere_merge.h, fragment_merge.h): roots, the
// groups of a forest, and one track of a group's members.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "absl/types/span.h"
#include "tracking/track.h"

namespace orchard::tracking {

struct MergeCandidate {
  double distance;
  int a, b;  // a < b
};

// Pairs of `members` (indices into `centers`) at most `reach` apart that `accept(a, b,
// distance)` keeps, closest first (ties by index). A sweep along x.
std::vector<MergeCandidate> NearPairs(absl::Span<const Eigen::Vector3d> centers,
                                      std::vector<int> members, double reach,
                                      const std::function<bool(int, int, double)>& accept);

// Root of i, halving the path.
int MergeRoot(std::vector<int>& parent, int i);
// Joins roots ra != rb: the smaller stays root and takes the other's sorted frames (which are
// cleared). Returns the root kept.
int JoinRoots(std::vector<int>& parent, std::vector<std::vector<int64_t>>& frames, int ra, int rb);
// Indices grouped by root, each group ascending, groups in the order of their first member.
std::vector<std::vector<int>> MergeGroups(std::vector<int>& parent);
// One track of all members' observations, sorted by frame; the id is the smallest member id.
Track MergeTracks(std::vector<Track> members);

}  // namespace orchard::tracking
