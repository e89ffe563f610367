#include "metrics/fruit_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "assignment/hungarian.h"
#include "metrics/point_grid.h"
#include "metrics/rigid_alignment.h"

namespace orchard::metrics {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct Matching {
  std::vector<int> truth_of_estimate;
  std::vector<int> estimate_of_truth;
  int matched = 0;
  double summed_distance_m = 0.0;
  int components = 0;
  int largest_component = 0;
};

class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Join(int a, int b) { parent_[Find(a)] = Find(b); }

 private:
  std::vector<int> parent_;
};

// Step (c): gated minimum-distance assignment, one Hungarian per connected component.
absl::StatusOr<Matching> AssignWithinGate(const std::vector<Eigen::Vector3d>& estimates,
                                          const std::vector<Eigen::Vector3d>& truths,
                                          double gate_m) {
  const int n = static_cast<int>(estimates.size());
  const int m = static_cast<int>(truths.size());
  Matching result;
  result.truth_of_estimate.assign(n, -1);
  result.estimate_of_truth.assign(m, -1);
  const PointGrid grid(truths, gate_m);
  std::vector<std::vector<int>> candidates(n);
  DisjointSets sets(n + m);
  for (int i = 0; i < n; ++i) {
    candidates[i] = grid.Within(estimates[i], gate_m);
    for (int j : candidates[i]) sets.Join(i, n + j);
  }
  // Members of each component that has at least one candidate pair, in index order.
  std::map<int, std::pair<std::vector<int>, std::vector<int>>> components;
  for (int i = 0; i < n; ++i) {
    if (!candidates[i].empty()) components[sets.Find(i)].first.push_back(i);
  }
  for (int j = 0; j < m; ++j) {
    const auto it = components.find(sets.Find(n + j));
    if (it != components.end()) it->second.second.push_back(j);
  }
  assignment::HungarianOptions options;
  options.max_cost = gate_m;
  for (const auto& [root, members] : components) {
    const auto& [rows, cols] = members;
    Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(
        static_cast<int>(rows.size()), static_cast<int>(cols.size()), assignment::kForbidden);
    std::map<int, int> col_of_truth;
    for (int c = 0; c < static_cast<int>(cols.size()); ++c) col_of_truth[cols[c]] = c;
    for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
      for (int j : candidates[rows[r]]) {
        cost(r, col_of_truth[j]) = (estimates[rows[r]] - truths[j]).norm();
      }
    }
    absl::StatusOr<assignment::Assignment> solved = assignment::SolveAssignment(cost, options);
    if (!solved.ok()) return solved.status();
    for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
      const int c = solved->row_to_col[r];
      if (c < 0) continue;
      result.truth_of_estimate[rows[r]] = cols[c];
      result.estimate_of_truth[cols[c]] = rows[r];
    }
    result.matched += solved->num_assigned;
    result.summed_distance_m += solved->total_cost;
    ++result.components;
    result.largest_component =
        std::max(result.largest_component, static_cast<int>(rows.size() + cols.size()));
  }
  return result;
}

// One alignment round's pairs: each estimate with its nearest true fruit within `gate_m`; a
// true fruit chosen by several estimates keeps the closest.
void NearestPairs(const std::vector<Eigen::Vector3d>& estimates,
                  const std::vector<Eigen::Vector3d>& truths, const PointGrid& truth_grid,
                  double gate_m, std::vector<Eigen::Vector3d>* source,
                  std::vector<Eigen::Vector3d>* target) {
  std::vector<int> best_estimate(truths.size(), -1);
  std::vector<double> best_distance(truths.size(), std::numeric_limits<double>::infinity());
  for (int i = 0; i < static_cast<int>(estimates.size()); ++i) {
    const int j = truth_grid.Nearest(estimates[i], gate_m);
    if (j < 0) continue;
    const double d = (estimates[i] - truths[j]).norm();
    if (d < best_distance[j]) {
      best_distance[j] = d;
      best_estimate[j] = i;
    }
  }
  source->clear();
  target->clear();
  for (int j = 0; j < static_cast<int>(truths.size()); ++j) {
    if (best_estimate[j] < 0) continue;
    source->push_back(estimates[best_estimate[j]]);
    target->push_back(truths[j]);
  }
}

std::vector<Eigen::Vector3d> Apply(const Eigen::Isometry3d& t,
                                   const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) out.push_back(t * p);
  return out;
}

// Step (b): the refined world <- world correction, and its report.
absl::StatusOr<Eigen::Isometry3d> FitCorrection(const std::vector<Eigen::Vector3d>& world,
                                                const std::vector<Eigen::Vector3d>& truths,
                                                const MatchOptions& options, SessionMatch* report) {
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  const PointGrid truth_grid(truths, options.alignment_gate_m);
  std::vector<Eigen::Vector3d> source, target;
  const int rounds = options.alignment_iterations;
  for (int round = 0; round < rounds; ++round) {
    const double fraction = rounds > 1 ? static_cast<double>(round) / (rounds - 1) : 0.0;
    const double gate =
        options.alignment_gate_m * std::pow(options.gate_m / options.alignment_gate_m, fraction);
    NearestPairs(Apply(correction, world), truths, truth_grid, gate, &source, &target);
    if (static_cast<int>(source.size()) < options.min_alignment_pairs) break;
    absl::StatusOr<RigidFit> fit =
        FitRigidTransform(source, target, options.min_alignment_spread_m);
    if (!fit.ok()) return fit.status();
    correction = fit->target_from_source * correction;
    report->alignment_rounds = round + 1;
    report->alignment_pairs = fit->pairs;
  }
  return correction;
}

}  // namespace

absl::Status MatchOptions::Validate() const {
  if (!(gate_m > 0.0) || !std::isfinite(gate_m)) {
    return absl::InvalidArgumentError(absl::StrCat("matching: gate_m must be > 0, not ", gate_m));
  }
  if (!(alignment_gate_m >= gate_m) || !std::isfinite(alignment_gate_m)) {
    return absl::InvalidArgumentError(absl::StrCat("matching: alignment_gate_m (", alignment_gate_m,
                                                   ") must be >= gate_m (", gate_m, ")"));
  }
  if (alignment_iterations < 0) {
    return absl::InvalidArgumentError("matching: alignment_iterations must be >= 0");
  }
  if (min_alignment_pairs < 1) {
    return absl::InvalidArgumentError("matching: min_alignment_pairs must be >= 1");
  }
  if (!(min_alignment_spread_m >= 0.0)) {
    return absl::InvalidArgumentError("matching: min_alignment_spread_m must be >= 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<SessionMatch> MatchSession(const TruthSession& truth,
                                          const EstimatedSession& estimate,
                                          const MatchOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::vector<Eigen::Vector3d> world, truths;
  world.reserve(estimate.fruits.size());
  for (const EstimatedFruit& f : estimate.fruits) {
    if (!f.position.allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("session ", estimate.id, " fruit ", f.id, ": position is not finite"));
    }
    world.push_back(truth.world_from_odom * f.position);  // step (a)
  }
  truths.reserve(truth.fruits.size());
  for (const TruthFruit& f : truth.fruits) truths.push_back(f.position);

  SessionMatch report;
  absl::StatusOr<Matching> plain = AssignWithinGate(world, truths, options.gate_m);
  if (!plain.ok()) return plain.status();
  report.matched_without_refinement = plain->matched;
  Matching chosen = *std::move(plain);
  std::vector<Eigen::Vector3d> chosen_positions = world;

  if (options.refine_alignment && options.alignment_iterations > 0 && !world.empty() &&
      !truths.empty()) {
    absl::StatusOr<Eigen::Isometry3d> correction = FitCorrection(world, truths, options, &report);
    if (!correction.ok()) return correction.status();
    if (report.alignment_rounds > 0) {
      std::vector<Eigen::Vector3d> refined_positions = Apply(*correction, world);
      absl::StatusOr<Matching> refined =
          AssignWithinGate(refined_positions, truths, options.gate_m);
      if (!refined.ok()) return refined.status();
      // A matching with fewer than 95 % of the other's pairs loses; otherwise the smaller median
      // distance wins (an offset keeps pairs at the gate's edge; a count of pairs within half
      // the gate kept a 2.6 cm offset for one such pair); equal medians: more pairs.
      const auto median = [&](const Matching& m, const std::vector<Eigen::Vector3d>& positions) {
        std::vector<double> d;
        for (size_t e = 0; e < positions.size(); ++e) {
          const int t = m.truth_of_estimate[e];
          if (t >= 0) d.push_back((positions[e] - truths[t]).norm());
        }
        if (d.empty()) return std::numeric_limits<double>::infinity();
        std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
        return d[d.size() / 2];
      };
      const double refined_median = median(*refined, refined_positions);
      const double chosen_median = median(chosen, chosen_positions);
      const bool better = refined->matched < 0.95 * chosen.matched   ? false
                          : chosen.matched < 0.95 * refined->matched ? true
                          : refined_median != chosen_median ? refined_median < chosen_median
                                                            : refined->matched >= chosen.matched;
      if (better) {  // step (d)
        report.refined = true;
        report.correction = *correction;
        chosen = *std::move(refined);
        chosen_positions = std::move(refined_positions);
      }
    }
  }

  report.world_positions = std::move(chosen_positions);
  report.truth_of_estimate = std::move(chosen.truth_of_estimate);
  report.estimate_of_truth = std::move(chosen.estimate_of_truth);
  report.matched = chosen.matched;
  report.summed_distance_m = chosen.summed_distance_m;
  report.components = chosen.components;
  report.largest_component = chosen.largest_component;
  report.correction_rotation_deg =
      Eigen::AngleAxisd(report.correction.rotation()).angle() * kRadToDeg;
  double shift = 0.0;
  for (size_t i = 0; i < world.size(); ++i) shift += (report.world_positions[i] - world[i]).norm();
  report.correction_mean_shift_m = world.empty() ? 0.0 : shift / static_cast<double>(world.size());
  return report;
}

}  // namespace orchard::metrics
