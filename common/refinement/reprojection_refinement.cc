#include "refinement/reprojection_refinement.h"

#include <ceres/ceres.h>

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "refinement/reprojection_cost.h"

namespace orchard::refinement {
namespace {

using Delta = std::array<double, 6>;

struct UsedObservation {
  int view = 0;
  Eigen::Vector2d pixel;
  double weight = 1.0;
};

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

ceres::LossFunction* MakeLoss(const RefineOptions& options) {
  if (options.loss == "huber") return new ceres::HuberLoss(options.loss_scale_px);
  if (options.loss == "cauchy") return new ceres::CauchyLoss(options.loss_scale_px);
  if (options.loss == "soft_l1") return new ceres::SoftLOneLoss(options.loss_scale_px);
  return nullptr;
}

std::optional<Eigen::Vector2d> Reproject(const geometry::CameraModel& camera,
                                         const geometry::Pose& map_from_camera,
                                         const Eigen::Vector3d& position, double min_depth) {
  return geometry::Project(camera, map_from_camera.inverse() * position, min_depth);
}

double RmsPx(const geometry::CameraModel& camera, const std::vector<fusion::CameraView>& views,
             const std::vector<UsedObservation>& used, const Eigen::Vector3d& position,
             double min_depth) {
  double sum = 0.0;
  int count = 0;
  for (const UsedObservation& o : used) {
    const auto pixel = Reproject(camera, views[o.view].map_from_camera, position, min_depth);
    if (!pixel) continue;
    sum += (*pixel - o.pixel).squaredNorm();
    ++count;
  }
  return count > 0 ? std::sqrt(sum / count) : 0.0;
}

absl::Status CheckInput(const std::vector<fusion::CameraView>& views,
                        const std::vector<FruitTrack>& fruits,
                        std::unordered_map<int64_t, int>& view_of_frame) {
  for (size_t i = 0; i < views.size(); ++i) {
    if (!views[i].map_from_camera.matrix().allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat("view ", i, " has a non-finite pose"));
    }
    if (!view_of_frame.emplace(views[i].frame, static_cast<int>(i)).second) {
      return absl::InvalidArgumentError(absl::StrCat("duplicate view frame ", views[i].frame));
    }
  }
  for (size_t j = 0; j < fruits.size(); ++j) {
    if (!Finite(fruits[j].initial_position_map)) {
      return absl::InvalidArgumentError(absl::StrCat("fruit ", j, " has a non-finite position"));
    }
    for (const PixelObservation& o : fruits[j].observations) {
      if (!o.pixel.allFinite() || !std::isfinite(o.weight)) {
        return absl::InvalidArgumentError(
            absl::StrCat("fruit ", j, " has a non-finite observation"));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<RefineResult> RefineFruitPositions(const geometry::CameraModel& camera,
                                                  const std::vector<fusion::CameraView>& views,
                                                  const std::vector<FruitTrack>& fruits,
                                                  const RefineOptions& options) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  ORCHARD_RETURN_IF_ERROR(camera.Validate());
  std::unordered_map<int64_t, int> view_of_frame;
  ORCHARD_RETURN_IF_ERROR(CheckInput(views, fruits, view_of_frame));

  RefineResult result;
  result.views = views;
  result.fruits.resize(fruits.size());
  result.positions_map.reserve(fruits.size());
  for (const FruitTrack& fruit : fruits) result.positions_map.push_back(fruit.initial_position_map);

  std::vector<std::vector<UsedObservation>> used(fruits.size());
  for (size_t j = 0; j < fruits.size(); ++j) {
    for (const PixelObservation& o : fruits[j].observations) {
      const auto it = view_of_frame.find(o.frame);
      const bool usable = it != view_of_frame.end() && o.weight > 0.0 &&
                          Reproject(camera, views[it->second].map_from_camera,
                                    fruits[j].initial_position_map, options.min_depth_m)
                              .has_value();
      if (!usable) {
        ++result.summary.observations_dropped;
        continue;
      }
      used[j].push_back({it->second, o.pixel, o.weight});
    }
    result.fruits[j].observations_used = static_cast<int>(used[j].size());
    result.fruits[j].initial_rms_px =
        RmsPx(camera, views, used[j], fruits[j].initial_position_map, options.min_depth_m);
    result.fruits[j].final_rms_px = result.fruits[j].initial_rms_px;
  }
  if (!options.enabled) return result;

  std::vector<Delta> deltas(views.size(), Delta{0, 0, 0, 0, 0, 0});
  std::vector<bool> view_in_problem(views.size(), false);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (size_t j = 0; j < fruits.size(); ++j) {
    if (static_cast<int>(used[j].size()) < options.min_observations_per_fruit) continue;
    double* position = result.positions_map[j].data();
    for (const UsedObservation& o : used[j]) {
      auto* cost = new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 3, 6>(new ReprojectionCost(
          camera, views[o.view].map_from_camera, o.pixel, o.weight, options.min_depth_m));
      problem.AddResidualBlock(cost, MakeLoss(options), position, deltas[o.view].data());
      view_in_problem[o.view] = true;
    }
    if (options.position_bound_m == 0.0) {
      problem.SetParameterBlockConstant(position);
    } else {
      for (int k = 0; k < 3; ++k) {
        const double x0 = fruits[j].initial_position_map[k];
        problem.SetParameterLowerBound(position, k, x0 - options.position_bound_m);
        problem.SetParameterUpperBound(position, k, x0 + options.position_bound_m);
      }
    }
    result.fruits[j].refined = true;
    ++result.summary.fruits_refined;
  }
  if (result.summary.fruits_refined == 0) return result;

  const PosePriorCost prior{options.pixel_sigma_px / options.pose_prior_rotation_sigma_rad,
                            options.pixel_sigma_px / options.pose_prior_translation_sigma_m};
  for (size_t i = 0; i < views.size(); ++i) {
    if (!view_in_problem[i]) continue;
    if (options.refine_poses) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PosePriorCost, 6, 6>(new PosePriorCost(prior)), nullptr,
          deltas[i].data());
      ++result.summary.poses_refined;
    } else {
      problem.SetParameterBlockConstant(deltas[i].data());
    }
  }

  ceres::Solver::Options solver_options;
  const bool has_pose_blocks = result.summary.poses_refined > 0;
  const bool positions_free = options.position_bound_m > 0.0;
  if (has_pose_blocks && positions_free) {
    solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
  } else {
    solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  }
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = options.num_threads;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
  std::string why;
  if (!solver_options.IsValid(&why)) return absl::InternalError(why);

  ceres::Solver::Summary summary;
  if (has_pose_blocks || positions_free) {
    ceres::Solve(solver_options, &problem, &summary);
    result.summary.solved = true;
    result.summary.usable = summary.IsSolutionUsable();
    result.summary.brief_report = summary.BriefReport();
    result.summary.termination_type = ceres::TerminationTypeToString(summary.termination_type);
    result.summary.iterations = static_cast<int>(summary.iterations.size());
    result.summary.initial_cost = summary.initial_cost;
    result.summary.final_cost = summary.final_cost;
    result.summary.seconds = summary.total_time_in_seconds;
    result.summary.residual_blocks = summary.num_residual_blocks;
    result.summary.linear_solver = ceres::LinearSolverTypeToString(summary.linear_solver_type_used);
  }
  if (!result.summary.usable) {
    for (size_t j = 0; j < fruits.size(); ++j) {
      result.positions_map[j] = fruits[j].initial_position_map;
    }
    return result;
  }

  for (size_t i = 0; i < views.size(); ++i) {
    if (view_in_problem[i] && options.refine_poses) {
      result.views[i].map_from_camera = ApplyDelta(views[i].map_from_camera, deltas[i].data());
    }
  }
  for (size_t j = 0; j < fruits.size(); ++j) {
    FruitRefinement& fruit = result.fruits[j];
    if (!fruit.refined) continue;
    fruit.final_rms_px =
        RmsPx(camera, result.views, used[j], result.positions_map[j], options.min_depth_m);
    const Eigen::Vector3d offset =
        (result.positions_map[j] - fruits[j].initial_position_map).cwiseAbs();
    fruit.at_bound = positions_free && offset.maxCoeff() > options.position_bound_m - 1e-3;
  }
  return result;
}

}  // namespace orchard::refinement
