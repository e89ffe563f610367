#include "tracking/fragment_merge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/base/median.h"
#include "tracking/merge_groups.h"

namespace orchard::tracking {
namespace {

// Pairs within `reach` with at least one fragment; tracks without a centre take no part.
std::vector<MergeCandidate> CandidatePairs(absl::Span<const std::optional<Eigen::Vector3d>> centers,
                                           const std::vector<bool>& is_short, double reach) {
  std::vector<Eigen::Vector3d> at(centers.size(), Eigen::Vector3d::Zero());
  std::vector<int> members;
  for (int i = 0; i < static_cast<int>(centers.size()); ++i) {
    if (!centers[i]) continue;
    at[i] = *centers[i];
    members.push_back(i);
  }
  return NearPairs(at, std::move(members), reach,
                   [&](int a, int b, double) { return is_short[a] || is_short[b]; });
}

// The distance between an observation of `a` and the observation of `b` nearest to it in
// frames (both with points), the least over a's observations; infinity when there is none.
double NearestInTimeDistance(const Track& a, const Track& b) {
  std::vector<const fusion::Observation*> with_points;
  for (const fusion::Observation& o : b.observations) {
    if (o.HasPoints()) with_points.push_back(&o);
  }
  double best = std::numeric_limits<double>::infinity();
  if (with_points.empty()) return best;
  for (const fusion::Observation& x : a.observations) {
    if (!x.HasPoints()) continue;
    const auto it = std::lower_bound(
        with_points.begin(), with_points.end(), x.frame,
        [](const fusion::Observation* o, int64_t frame) { return o->frame < frame; });
    const fusion::Observation* y = it == with_points.end() ? with_points.back() : *it;
    if (it != with_points.begin() && it != with_points.end() &&
        x.frame - (*(it - 1))->frame < (*it)->frame - x.frame) {
      y = *(it - 1);
    }
    best = std::min(best, (x.centroid_map - y->centroid_map).norm());
  }
  return best;
}

// The candidates re-ranked by NearestInTimeDistance (the smaller of the two directions), those
// beyond `reach` dropped; closest first, ties by index.
std::vector<MergeCandidate> RankedNearestInTime(absl::Span<const Track> tracks,
                                                std::vector<MergeCandidate> candidates,
                                                double reach) {
  std::vector<MergeCandidate> kept;
  for (MergeCandidate c : candidates) {
    c.distance = std::min(NearestInTimeDistance(tracks[c.a], tracks[c.b]),
                          NearestInTimeDistance(tracks[c.b], tracks[c.a]));
    if (c.distance <= reach) kept.push_back(c);
  }
  std::sort(kept.begin(), kept.end(), [](const MergeCandidate& x, const MergeCandidate& y) {
    return std::tie(x.distance, x.a, x.b) < std::tie(y.distance, y.a, y.b);
  });
  return kept;
}

// Diameter of the disc of the mask's area, pixels.
double EquivalentDiameterPx(const fusion::Observation& o) {
  return std::sqrt(4.0 * std::max(0, o.area_px) / M_PI);
}

}  // namespace

absl::Status FragmentMergeOptions::Validate() const {
  if (!(max_distance_m >= 0.0 && max_distance_m <= 1.0)) {
    return absl::InvalidArgumentError("fragment merge max_distance_m must be in [0, 1] m");
  }
  if (!(max_lateral_m >= 0.0 && max_lateral_m <= 1.0)) {
    return absl::InvalidArgumentError("fragment merge max_lateral_m must be in [0, 1] m");
  }
  if (!(max_mask_px >= 0.0) || !(max_session_mask_px >= 0.0) ||
      !(fast_camera_max_session_mask_px >= 0.0)) {
    return absl::InvalidArgumentError(
        "fragment merge max_mask_px, max_session_mask_px and fast_camera_max_session_mask_px "
        "must be >= 0");
  }
  return absl::OkStatus();
}

FragmentMergeOptions AtFrameRate(FragmentMergeOptions options, double frame_rate_hz,
                                 double reference_rate_hz) {
  // 1 % of slack: a 5 Hz camera's measured rate scatters around 5.
  if (reference_rate_hz > 0.0 && frame_rate_hz > 1.01 * reference_rate_hz) {
    options.max_session_mask_px = options.fast_camera_max_session_mask_px;
  }
  return options;
}

double MedianMaskDiameterPx(absl::Span<const Track> tracks) {
  std::vector<double> d;
  for (const Track& t : tracks) {
    for (const fusion::Observation& o : t.observations) {
      d.push_back(EquivalentDiameterPx(o));
    }
  }
  return UpperMedian(std::move(d));
}

double MedianApparentDiameterM(absl::Span<const Track> tracks, double fx) {
  std::vector<double> d;
  if (!(fx > 0.0)) return 0.0;
  for (const Track& t : tracks) {
    for (const fusion::Observation& o : t.observations) {
      if (o.depth_m > 0.0) d.push_back(EquivalentDiameterPx(o) * o.depth_m / fx);
    }
  }
  return UpperMedian(std::move(d));
}

bool FragmentMergeActive(absl::Span<const Track> tracks, const FragmentMergeOptions& options) {
  if (!(options.max_distance_m > 0.0)) return false;
  return options.max_session_mask_px <= 0.0 ||
         MedianMaskDiameterPx(tracks) <= options.max_session_mask_px;
}

double MeanMaskDiameterPx(const Track& track) {
  if (track.observations.empty()) return 0.0;
  double sum = 0.0;
  for (const fusion::Observation& o : track.observations) {
    sum += EquivalentDiameterPx(o);
  }
  return sum / static_cast<double>(track.observations.size());
}

bool IsFragment(const Track& track, bool counted, const FragmentMergeOptions& options) {
  if (counted) return false;
  return options.max_mask_px <= 0.0 || MeanMaskDiameterPx(track) <= options.max_mask_px;
}

absl::StatusOr<FragmentMergeResult> GroupFragments(
    absl::Span<const Track> tracks, absl::Span<const std::optional<Eigen::Vector3d>> centers,
    const std::vector<bool>& is_short, const FragmentMergeOptions& options) {
  if (options.max_lateral_m > 0.0) {
    return absl::InvalidArgumentError(
        "fragment merge max_lateral_m needs the camera and views of the session");
  }
  return GroupFragments(tracks, centers, is_short, options, geometry::CameraModel{}, {});
}

absl::StatusOr<FragmentMergeResult> GroupFragments(
    absl::Span<const Track> tracks, absl::Span<const std::optional<Eigen::Vector3d>> centers,
    const std::vector<bool>& is_short, const FragmentMergeOptions& options,
    const geometry::CameraModel& camera, absl::Span<const fusion::CameraView> views) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (centers.size() != tracks.size() || is_short.size() != tracks.size()) {
    return absl::InvalidArgumentError(absl::StrCat("fragment merge: ", tracks.size(), " tracks, ",
                                                   centers.size(), " centres, ", is_short.size(),
                                                   " short flags"));
  }
  const int n = static_cast<int>(tracks.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int64_t>> frames(n);
  std::vector<int> long_members(n);
  for (int i = 0; i < n; ++i) {
    frames[i] = FrameSet(tracks[i]);
    long_members[i] = is_short[i] ? 0 : 1;
  }

  FragmentMergeResult result;
  if (options.max_distance_m > 0.0) {
    std::vector<MergeCandidate> candidates =
        CandidatePairs(centers, is_short, options.max_distance_m);
    if (options.nearest_in_time) {
      candidates = RankedNearestInTime(tracks, std::move(candidates), options.max_distance_m);
    }
    for (const MergeCandidate& c : candidates) {
      const int ra = MergeRoot(parent, c.a), rb = MergeRoot(parent, c.b);
      if (ra == rb) continue;
      if (long_members[ra] + long_members[rb] > 1 || !DisjointFrames(frames[ra], frames[rb])) {
        ++result.merges_blocked;
        continue;
      }
      if (options.max_lateral_m > 0.0 &&
          !WithinLateral(PairLateralOffsetM(camera, views, tracks[c.a], centers[c.a], tracks[c.b],
                                            centers[c.b]),
                         options.max_lateral_m)) {
        ++result.merges_refused_lateral;
        continue;
      }
      const int long_total = long_members[ra] + long_members[rb];
      long_members[JoinRoots(parent, frames, ra, rb)] = long_total;
      ++result.merges;
    }
  }
  result.groups = MergeGroups(parent);
  return result;
}

}  // namespace orchard::tracking
