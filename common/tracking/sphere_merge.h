#pragma once

// Sphere merge (ours), after sizing and refinement: two fruits cannot overlap, so tracks with
// disjoint frame sets whose sized spheres have centres closer than `max_distance_fraction` x the
// larger diameter are one fruit. These are mostly the passes on the two sides of a row that
// re-identification left apart: when the passes disagree by a few centimetres, the footprints
// of a small fruit miss each other while its centres still agree. Pairs merge closest first
// with a union-find; a merge whose groups share a frame is refused unless the centres are nearer
// than `max_shared_distance_fraction` x the larger diameter and, in most shared frames, the two
// masks together span at most `max_shared_span_fraction` x that diameter at their depth: pieces
// of one fruit that the segmenter split in the same frames lie inside one fruit's disc, two
// fruits side by side span two. Tracks without a diameter never merge.
// A pair sharing frames that these rules refuse may still merge by the one-sphere test: centres
// nearer than `one_sphere_reach_fraction` x the larger of their diameters and the session's
// median, and the caller's test (the union of their points is one fruit-sized sphere) passes.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "tracking/merge_groups.h"
#include "tracking/track.h"

namespace orchard::tracking {

struct SphereMergeOptions {
  double max_distance_fraction = 0.0;  // 0: off
  // Pairs this close merge even when their frames overlap (0: never; at most 1) if their masks
  // in the shared frames are compact (see above).
  double max_shared_distance_fraction = 0.0;
  double max_shared_span_fraction = 1.5;
  // In these rules a track's diameter is at least this fraction of the median diameter of all
  // the tracks (0: its own): a piece of a fruit is sized from its part, and two pieces of it
  // read as two small fruit side by side.
  double diameter_floor = 0.0;
  // The one-sphere test's reach (0: off), and, for the caller's test, the largest diameter of
  // the union's sphere (x the session's median), the least share of each track's points on it,
  // and its largest RMS residual (x the session's median of the fruits' own sphere fits).
  double one_sphere_reach_fraction = 0.0;
  double one_sphere_max_diameter_ratio = 1.25;
  double one_sphere_min_inlier_fraction = 0.5;
  double one_sphere_max_rms_ratio = 1.2;

  absl::Status Validate() const;
};

struct SphereMergeResult {
  // Indices into the input, each group ascending, groups in the order of their first member;
  // every input index is in exactly one group.
  std::vector<std::vector<int>> groups;
  int64_t merges = 0;
  int64_t merges_blocked_by_frames = 0;
  int64_t merges_with_shared_frames = 0;  // included in `merges`
  int64_t merges_by_one_sphere = 0;       // included in `merges_with_shared_frames`
};

// Whether tracks a and b (indices into the input) are one fruit by their points; given the
// session's median diameter.
using OneSphereTest = std::function<bool(int a, int b, double median_diameter_m)>;

// `focal_px`: the camera's focal length in pixels, for the span of masks in shared frames.
absl::StatusOr<SphereMergeResult> GroupOverlappingFruits(
    absl::Span<const Track> tracks, absl::Span<const Eigen::Vector3d> centers,
    absl::Span<const std::optional<double>> diameters_m, double focal_px,
    const SphereMergeOptions& options, const OneSphereTest& one_sphere = nullptr);

}  // namespace orchard::tracking
