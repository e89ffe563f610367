#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "fusion/observation.h"
#include "geometry/camera_model.h"
#include "refinement/refine_options.h"

namespace orchard::refinement {

// One fruit's pixel centroid x_ij in frame i, with its weight a_ij.
struct PixelObservation {
  int64_t frame = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double weight = 1.0;
};

// A fruit to refine: its initial map position X_j0 and its observations.
struct FruitTrack {
  Eigen::Vector3d initial_position_map = Eigen::Vector3d::Zero();
  std::vector<PixelObservation> observations;
};

struct FruitRefinement {
  bool refined = false;         // had enough usable observations to enter the problem
  int observations_used = 0;    // in a known frame, in front of the camera
  double initial_rms_px = 0.0;  // unweighted, over the used observations (0 when none)
  double final_rms_px = 0.0;
  bool at_bound = false;  // some coordinate ended within 1 mm of its box
};

// The Ceres summary as data.
struct RefineSummary {
  bool solved = false;  // Ceres ran (false: disabled, or nothing to refine)
  bool usable = false;  // Ceres' IsSolutionUsable(); when false the initial values are kept
  std::string brief_report;
  std::string termination_type;
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double seconds = 0.0;
  int residual_blocks = 0;
  int fruits_refined = 0;
  int poses_refined = 0;
  int observations_dropped = 0;  // unknown frame, non-positive weight, or behind the camera
  std::string linear_solver;
};

struct RefineResult {
  std::vector<Eigen::Vector3d> positions_map;  // one per input fruit, in input order
  std::vector<fusion::CameraView> views;       // the input views with refined poses
  std::vector<FruitRefinement> fruits;
  RefineSummary summary;
};

// Minimises sum_ij a_ij rho(|| x_ij - proj(R_i, t_i, X_j) ||^2) (pinhole + radtan) over the
// fruit positions, within X_j0 +- d, and (optionally) the poses of the views that observe a
// refined fruit, held near odometry by prior residuals (see RefineOptions). Degenerate input
// (no fruits, fruits with too few observations, unknown frames) is not an error: those fruits
// keep X_j0. Errors: invalid options or camera, non-finite input, duplicate view frames.
absl::StatusOr<RefineResult> RefineFruitPositions(const geometry::CameraModel& camera,
                                                  const std::vector<fusion::CameraView>& views,
                                                  const std::vector<FruitTrack>& fruits,
                                                  const RefineOptions& options);

}  // namespace orchard::refinement
