#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace orchard::trees {

struct TrunkOptions {
  // Ground: a low percentile of z in each cell; cells with fewer than ground_min_points pool
  // their 8 neighbours; still fewer: the median ground of all cells.
  double ground_cell_m = 0.5;
  double ground_percentile = 0.05;
  int ground_min_points = 20;
  // Then a cell more than ground_max_step_m above the median of the cells within
  // ground_smooth_cells of it (a (2n+1)^2 block) takes that median: under a canopy the lowest
  // points of a cell may be leaves.
  int ground_smooth_cells = 2;
  double ground_max_step_m = 0.08;
  // The slice above the ground that cuts trunks and posts below the canopy (lowest leaves at
  // about 0.5 m in the simulator).
  double slice_min_m = 0.2;
  double slice_max_m = 0.45;
  // Euclidean clustering of the slice points in x-y (PCL, kd-tree).
  double cluster_tolerance_m = 0.06;
  int min_cluster_points = 8;
  int max_cluster_points = 20000;
  // A trunk: vertical (its points span this share of the slice height), narrow.
  double min_height_fraction = 0.6;
  double min_radius_m = 0.02;
  // Generous: odometry drift between the two sides of a row draws a trunk as two arcs offset
  // by up to 15 cm, which one cluster holds (or two, merged below).
  double max_radius_m = 0.18;
  double max_extent_m = 0.45;
  // Candidates closer than this are one stem (trees stand >= 2 x this from the posts between
  // them).
  double merge_distance_m = 0.25;
  // Posts versus trunks: a trunk carries a canopy that starts right above it. Points in a low
  // canopy band above the ground within canopy_radius_m of the axis (beyond
  // canopy_inner_radius_m, the pole itself) are counted; a candidate with fewer than
  // post_canopy_ratio x the candidates' median, or fewer than min_canopy_points, is a post.
  // In the simulator posts stand between trees and at the row ends, 5 cm in radius like the
  // trunks (so the diameter does not tell them apart), and the spindle canopy is narrow at its
  // base (0.29-0.43 m radius from 0.6 to 0.8 m): the gap above a post is empty there, while
  // higher up the canopies of neighbouring trees meet above it.
  bool classify_posts = true;
  double canopy_band_min_m = 0.5;
  double canopy_band_max_m = 0.8;
  double canopy_radius_m = 0.3;
  double canopy_inner_radius_m = 0.1;
  // On the simulator's maps posts hold 0.15-0.4 x the median, trees 0.85-1.15 x.
  double post_canopy_ratio = 0.6;
  int min_canopy_points = 10;
  // Second cue: trees stand on a regular lattice along their row, posts between them (at half
  // a spacing). The lattice is fitted to the candidates the canopy cue keeps (spacing: their
  // median gap, then spacing and phase by least squares over their lattice indices); a
  // candidate more than lattice_tolerance x the spacing off it is a post. Rows (split at
  // row_gap_m across) with fewer than 4 candidates or 3 canopy-kept ones skip this cue.
  bool lattice_posts = true;
  double lattice_tolerance = 0.25;
  double row_gap_m = 1.5;

  absl::Status Validate() const;
};

struct DetectedTrunk {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // axis at ground height, map frame
  double radius_m = 0.0;
  int points = 0;         // slice points of its cluster(s)
  int canopy_points = 0;  // in the canopy band around it
  bool is_post = false;
  bool off_lattice = false;
};

// A slice cluster that is neither a trunk nor a post, and why.
struct RejectedCluster {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  int points = 0;
  std::string reason;
};

struct TrunkDetection {
  std::vector<DetectedTrunk> trunks;
  std::vector<DetectedTrunk> posts;
  int slice_points = 0;
  int clusters = 0;
  int rejected_clusters = 0;  // not vertical, too wide, or radius out of range
  std::vector<RejectedCluster> rejected;
  double ground_z_median = 0.0;
};

// Trunks (and trellis posts, apart) in a voxel-downsampled accumulated LiDAR map (map frame,
// z up). An empty map gives an empty detection. Errors: invalid options.
absl::StatusOr<TrunkDetection> DetectTrunks(const std::vector<Eigen::Vector3f>& map_points,
                                            const TrunkOptions& options = {});

}  // namespace orchard::trees
