#pragma once

// Trunk and post landmarks for the pose correction: the centre of a stem is the same point from
// whichever side the LiDAR sees it, while the surface it shows is not. Two passes on opposite
// sides of a row see opposite halves of each trunk, so a surface map cannot tell how far apart
// the passes are across the row; the centres can. Per scan: a slice of the points just above
// the ground, clustered, each cluster fitted with a circle; the centres are matched to the
// landmarks of earlier scans. Eigen only.

#include <Eigen/Core>
#include <vector>

#include "absl/status/status.h"

namespace orchard::fusion {

struct TrunkLandmarkOptions {
  // Off: no landmarks (the corrector registers on the surface map alone).
  bool enabled = true;
  // Scan points within this horizontal distance of the sensor are searched.
  double max_range_m = 8.0;
  // Ground: the lowest point of each cell of this size (cells with fewer than
  // ground_min_points points take the median of the others).
  double ground_cell_m = 1.0;
  int ground_min_points = 10;
  // The slice above the ground that cuts stems below the canopy.
  double slice_min_m = 0.2;
  double slice_max_m = 0.45;
  // Slice points are clustered on a grid of this cell size (8-connected cells).
  double cluster_cell_m = 0.04;
  int min_points = 15;
  double max_extent_m = 0.35;
  // Its points must span this share of the slice height (a stem, not a low branch or a tuft).
  double min_height_fraction = 0.6;
  // Circle fit: radius in [min_radius_m, max_radius_m], RMS distance to it at most max_rms_m.
  double min_radius_m = 0.02;
  double max_radius_m = 0.15;
  double max_rms_m = 0.015;
  // A centre matches the nearest landmark within association_gate_m when the second nearest
  // is at least ambiguity_ratio x as far.
  double association_gate_m = 0.3;
  double ambiguity_ratio = 2.0;
  // Standard deviation of a centre in the registration, at least (the fit's covariance when
  // larger; a half circle seen from one side is less certain along the line of sight).
  double min_sigma_m = 0.01;
  // Scan points within this horizontal distance of a stem's centre are left out of the
  // surface registration: the half of a stem in view is biased by the view, its centre is not.
  double exclusion_radius_m = 0.15;
  // A landmark is used once it has been seen in this many scans.
  int min_landmark_observations = 3;

  absl::Status Validate() const;
};

struct CircleFit {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double rms = 0.0;  // RMS distance of the points to the circle
  // Covariance of the centre from the fit (Gauss-Newton, residual variance rms^2).
  Eigen::Matrix2d center_covariance = Eigen::Matrix2d::Identity();
  bool ok = false;  // false: fewer than 3 points or a degenerate (collinear) set
};

// Geometric least-squares circle: an algebraic (Kasa) start refined by Gauss-Newton on the
// distances to the circle.
CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points, int iterations = 10);

struct TrunkObservation {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // axis point at the slice's mean height
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  double radius = 0.0;
  int points = 0;
};

// The stems in `points` (one scan, map frame) within max_range_m of `sensor` horizontally.
std::vector<TrunkObservation> ExtractTrunks(const std::vector<Eigen::Vector3f>& points,
                                            const Eigen::Vector3d& sensor,
                                            const TrunkLandmarkOptions& options);

class TrunkLandmarks {
 public:
  struct Landmark {
    Eigen::Vector2d center = Eigen::Vector2d::Zero();  // mean of the corrected centres
    double z = 0.0;
    int observations = 0;
  };

  explicit TrunkLandmarks(TrunkLandmarkOptions options = {}) : options_(options) {}

  static constexpr int kNone = -1;       // no landmark within the gate
  static constexpr int kAmbiguous = -2;  // two within the gate, or one too young to use

  // For each centre, the index of its landmark, kNone or kAmbiguous. Landmarks seen in fewer
  // than min_landmark_observations scans match only when `include_young`.
  std::vector<int> Associate(const std::vector<Eigen::Vector2d>& centers, bool include_young) const;
  // Adds the (corrected) centres: into their landmark (`match` from Associate with
  // include_young), as a new landmark (kNone) or not at all (kAmbiguous: a new one there would
  // make its neighbourhood ambiguous for good).
  void Update(const std::vector<Eigen::Vector3d>& centers, const std::vector<int>& match);
  // Drops landmarks farther than radius_m horizontally from `center`.
  void Prune(const Eigen::Vector3d& center, double radius_m);

  const std::vector<Landmark>& landmarks() const { return landmarks_; }

 private:
  TrunkLandmarkOptions options_;
  std::vector<Landmark> landmarks_;
};

}  // namespace orchard::fusion
