#pragma once

// Matching of a session's estimated fruits to its ground-truth fruits.
//
// The estimated positions are in the session's odometry frame; the true ones in the world frame,
// with the session's `world_from_odom` from the ground truth. The procedure:
//  (a) map every estimate into the world with world_from_odom;
//  (b) refine with a rigid correction (rotation + translation, no scale; Kabsch/Umeyama), fitted
//      on a gated nearest-neighbour matching and iterated `alignment_iterations` times, the gate
//      shrinking geometrically from `alignment_gate_m` to `gate_m`. Each round pairs every
//      estimate with its nearest true fruit within the round's gate; a true fruit chosen by
//      several estimates keeps the closest (one-to-one). Fewer than `min_alignment_pairs` pairs
//      stop the rounds (a 6-degree-of-freedom fit on a handful of fruits would absorb their
//      estimation error rather than a frame error). When the paired estimates lie near a line or a
//      point (second principal spread below `min_alignment_spread_m`) a round fits a translation
//      only. Iterating lets a small drift or frame error, even larger than the final gate, be
//      absorbed;
//  (c) the final matching is a minimum-cost assignment (our Hungarian, assignment/hungarian.h)
//      on Euclidean distance, pairs farther than `gate_m` forbidden: the most pairs, then the
//      least summed distance. It is solved on each connected component of the gate graph
//      separately (exactly the same optimum, much faster);
//  (d) the refined correction is kept if its matching has the smaller median distance, unless
//      either matching has fewer than 95 % of the other's pairs (then the one with more pairs;
//      equal medians: no fewer pairs); otherwise the correction is the identity. A start-pose offset keeps pairs at the gate's
//      edge, so it is not kept for their sake.
// True fruits of every kind are candidates (observable or not): an estimate of a fruit that a
// human would not count is still a correct fruit.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "metrics/estimate.h"
#include "metrics/truth.h"

namespace orchard::metrics {

struct MatchOptions {
  double gate_m = 0.10;  // final matching: farther pairs are never matched
  bool refine_alignment = true;
  double alignment_gate_m = 0.30;  // nearest-neighbour gate of the first alignment round
  int alignment_iterations = 5;
  int min_alignment_pairs = 10;
  double min_alignment_spread_m = 0.05;

  absl::Status Validate() const;
};

struct SessionMatch {
  // Estimates in the world frame: correction * world_from_odom * position.
  std::vector<Eigen::Vector3d> world_positions;
  std::vector<int> truth_of_estimate;  // index into TruthSession::fruits, or -1
  std::vector<int> estimate_of_truth;  // index into EstimatedSession::fruits, or -1
  int matched = 0;
  double summed_distance_m = 0.0;

  // Report of the alignment.
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();  // refined world <- world
  bool refined = false;  // the correction was fitted and kept (step d)
  int alignment_rounds = 0;
  int alignment_pairs = 0;  // pairs of the last round
  double correction_rotation_deg = 0.0;
  double correction_mean_shift_m = 0.0;  // mean |correction * p - p| over the estimates
  int matched_without_refinement = 0;
  // Report of the assignment.
  int components = 0;         // connected components of the gate graph
  int largest_component = 0;  // estimates + true fruits in the largest one
};

absl::StatusOr<SessionMatch> MatchSession(const TruthSession& truth,
                                          const EstimatedSession& estimate,
                                          const MatchOptions& options);

}  // namespace orchard::metrics
