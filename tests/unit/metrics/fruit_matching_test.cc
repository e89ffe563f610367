#include "metrics/fruit_matching.h"

#include <gtest/gtest.h>

#include <random>

#include "metrics/point_grid.h"

namespace orchard::metrics {
namespace {

TruthSession Truths(const std::vector<Eigen::Vector3d>& positions) {
  TruthSession s;
  s.date = "2024-06-12";
  for (size_t i = 0; i < positions.size(); ++i) {
    s.fruits.push_back({"F" + std::to_string(i), "T1", positions[i], 0.05, true});
  }
  return s;
}

EstimatedSession Estimates(const std::vector<Eigen::Vector3d>& positions) {
  EstimatedSession s;
  s.id = "S1";
  for (size_t i = 0; i < positions.size(); ++i) {
    s.fruits.push_back({"E" + std::to_string(i), positions[i], 0.05, "T1", ""});
  }
  return s;
}

MatchOptions NoRefinement() {
  MatchOptions o;
  o.refine_alignment = false;
  return o;
}

TEST(FruitMatchingTest, HungarianBeatsGreedyNearestNeighbour) {
  // Greedy: e0 takes t1 (4 cm), then e1 has only t0 at 16 cm, beyond the gate: one match.
  // The assignment matches both at 6 cm each.
  const TruthSession truth = Truths({{0, 0, 0}, {0.10, 0, 0}});
  const EstimatedSession est = Estimates({{0.06, 0, 0}, {0.16, 0, 0}});
  const absl::StatusOr<SessionMatch> m = MatchSession(truth, est, NoRefinement());
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->matched, 2);
  EXPECT_EQ(m->truth_of_estimate, (std::vector<int>{0, 1}));
  EXPECT_EQ(m->estimate_of_truth, (std::vector<int>{0, 1}));
  EXPECT_NEAR(m->summed_distance_m, 0.12, 1e-12);
  EXPECT_EQ(m->components, 1);
  EXPECT_EQ(m->largest_component, 4);
}

TEST(FruitMatchingTest, GateIsAnOption) {
  const TruthSession truth = Truths({{0, 0, 0}});
  const EstimatedSession est = Estimates({{0.11, 0, 0}});
  EXPECT_EQ(MatchSession(truth, est, NoRefinement())->matched, 0);
  MatchOptions wide = NoRefinement();
  wide.gate_m = 0.12;
  wide.alignment_gate_m = 0.3;
  EXPECT_EQ(MatchSession(truth, est, wide)->matched, 1);
}

TEST(FruitMatchingTest, WorldFromOdomIsApplied) {
  TruthSession truth = Truths({{10, 0, 1}, {10, 1, 1}});
  truth.world_from_odom.translate(Eigen::Vector3d(10, 0, 0));
  truth.world_from_odom.rotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  // odom (0, 0, 1) -> world (10, 0, 1); odom (1, 0, 1) -> world (10, 1, 1).
  const EstimatedSession est = Estimates({{1, 0, 1}, {0, 0, 1}});
  const absl::StatusOr<SessionMatch> m = MatchSession(truth, est, NoRefinement());
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->truth_of_estimate, (std::vector<int>{1, 0}));
  EXPECT_TRUE(m->world_positions[0].isApprox(Eigen::Vector3d(10, 1, 1)));
}

TEST(FruitMatchingTest, RefinementKeepsTheBetterMatching) {
  // Three estimates on a line (no rotation can be fitted), one far outlier pulls the
  // translation: step (d) keeps whichever matching is better.
  const TruthSession truth = Truths({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}});
  const EstimatedSession est = Estimates({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3.25, 0, 0}});
  MatchOptions few;
  few.min_alignment_pairs = 3;
  const absl::StatusOr<SessionMatch> refined = MatchSession(truth, est, few);
  const absl::StatusOr<SessionMatch> plain = MatchSession(truth, est, NoRefinement());
  ASSERT_TRUE(refined.ok() && plain.ok());
  EXPECT_EQ(plain->matched, 3);
  EXPECT_GE(refined->alignment_rounds, 1);
  EXPECT_GE(refined->matched, plain->matched);
  EXPECT_EQ(refined->matched_without_refinement, 3);
}

// 200 fruits on a grid, every estimate `offset_m` off in x (a start-pose error).
void OffsetGrid(std::vector<Eigen::Vector3d>* truths, std::vector<Eigen::Vector3d>* estimates,
                double offset_m = 0.06) {
  for (int i = 0; i < 20; ++i) {
    for (int k = 0; k < 10; ++k) {
      truths->emplace_back(0.5 * i, 0.1 * (k % 3), 0.5 * k);
      estimates->push_back(truths->back() + Eigen::Vector3d(offset_m, 0, 0));
    }
  }
}

TEST(FruitMatchingTest, RefinementMayLoseOneEdgePairToRemoveAnOffset) {
  // 200 fruits seen 6 cm off (a start-pose error); one estimate is 5 cm on the other side of its
  // fruit, so the correction moves it 11 cm away, past the gate. Keeping the offset for that one
  // pair would leave every position 6 cm wrong.
  std::vector<Eigen::Vector3d> truths, estimates;
  OffsetGrid(&truths, &estimates);
  estimates[7] = truths[7] + Eigen::Vector3d(-0.05, 0, 0);
  const absl::StatusOr<SessionMatch> m =
      MatchSession(Truths(truths), Estimates(estimates), MatchOptions());
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->matched_without_refinement, 200);
  EXPECT_TRUE(m->refined);
  EXPECT_EQ(m->matched, 199);
  EXPECT_NEAR(m->correction.translation().x(), -0.06, 0.005);
  EXPECT_LT(m->summed_distance_m / m->matched, 0.01);
}

TEST(FruitMatchingTest, AnOffsetIsRemovedEvenWhenSeveralEdgePairsAreLost) {
  // As above with 6 of 200 estimates (3 %) on the wrong side of their fruits: the offset still
  // goes: the refined matching keeps 97 % of the pairs with a smaller median distance.
  std::vector<Eigen::Vector3d> truths, estimates;
  OffsetGrid(&truths, &estimates);
  for (int i : {7, 33, 68, 101, 150, 188}) estimates[i] = truths[i] + Eigen::Vector3d(-0.05, 0, 0);
  const absl::StatusOr<SessionMatch> m =
      MatchSession(Truths(truths), Estimates(estimates), MatchOptions());
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->matched_without_refinement, 200);
  EXPECT_TRUE(m->refined);
  EXPECT_EQ(m->matched, 194);
  EXPECT_NEAR(m->correction.translation().x(), -0.06, 0.005);
}

TEST(FruitMatchingTest, ASmallOffsetGoesThoughOnePairLeavesTheGatesCore) {
  // Every estimate 2.6 cm off; one 3 cm on the other side of its fruit, 5.6 cm away once the
  // offset is removed: within the gate, outside its core (half the gate).
  std::vector<Eigen::Vector3d> truths, estimates;
  OffsetGrid(&truths, &estimates, 0.026);
  estimates[7] = truths[7] + Eigen::Vector3d(-0.03, 0, 0);
  const absl::StatusOr<SessionMatch> m =
      MatchSession(Truths(truths), Estimates(estimates), MatchOptions());
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->refined);
  EXPECT_EQ(m->matched, 200);
  EXPECT_NEAR(m->correction.translation().x(), -0.026, 0.003);
}

TEST(FruitMatchingTest, ManyMorePairsWinOverASmallerMedian) {
  // 20 of 200 estimates sit on their fruits; the other 180 are 12 cm off (past the gate) with
  // +-3 cm of scatter. The correction matches the 180 at a median of a few centimetres: it is
  // kept although the 20 alone had a median of 0.
  std::vector<Eigen::Vector3d> truths, estimates;
  OffsetGrid(&truths, &estimates, 0.12);
  for (size_t i = 0; i < estimates.size(); ++i) {
    if (i % 10 == 0) {
      estimates[i] = truths[i];
    } else {
      estimates[i].z() += 0.03 * (static_cast<int>(i % 3) - 1);
    }
  }
  const absl::StatusOr<SessionMatch> m =
      MatchSession(Truths(truths), Estimates(estimates), MatchOptions());
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->matched_without_refinement, 20);
  EXPECT_TRUE(m->refined);
  EXPECT_GE(m->matched, 180);
}

TEST(FruitMatchingTest, ComponentsMatchTheWholeProblem) {
  // Many fruits in small clusters: per-component assignment on a big random scene agrees with
  // itself whatever the input order (a cheap check of the component bookkeeping).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 3.0), n(-0.04, 0.04);
  std::vector<Eigen::Vector3d> t, e;
  for (int i = 0; i < 300; ++i) {
    t.emplace_back(u(rng), u(rng), u(rng));
    if (i % 7 != 0) e.push_back(t.back() + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  }
  const absl::StatusOr<SessionMatch> m = MatchSession(Truths(t), Estimates(e), NoRefinement());
  ASSERT_TRUE(m.ok());
  std::vector<Eigen::Vector3d> e_reversed(e.rbegin(), e.rend());
  const absl::StatusOr<SessionMatch> r =
      MatchSession(Truths(t), Estimates(e_reversed), NoRefinement());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(m->matched, r->matched);
  EXPECT_NEAR(m->summed_distance_m, r->summed_distance_m, 1e-9);
  EXPECT_GT(m->components, 50);
  EXPECT_GE(m->matched, 240);
  for (size_t i = 0; i < e.size(); ++i) {
    const int j = m->truth_of_estimate[i];
    if (j >= 0) {
      EXPECT_LE((e[i] - t[j]).norm(), 0.10);
    }
  }
}

TEST(FruitMatchingTest, TooFewPairsLeaveWorldFromOdomAlone) {
  // Five fruits with a few centimetres of error each: the default needs 10 pairs to fit.
  const TruthSession truth = Truths({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}});
  const EstimatedSession est =
      Estimates({{0.02, 0, 0}, {1, 0.03, 0}, {0, 1, 0.04}, {0, 0, 1}, {1, 1, 1}});
  const absl::StatusOr<SessionMatch> m = MatchSession(truth, est, MatchOptions{});
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->alignment_rounds, 0);
  EXPECT_FALSE(m->refined);
  EXPECT_EQ(m->matched, 5);
  EXPECT_NEAR(m->summed_distance_m, 0.09, 1e-12);
}

TEST(FruitMatchingTest, NonFinitePositionIsAnError) {
  const EstimatedSession est = Estimates({{std::nan(""), 0, 0}});
  EXPECT_EQ(MatchSession(Truths({{0, 0, 0}}), est, MatchOptions{}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PointGridTest, RadiusQueriesAgreeWithBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 500; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  const PointGrid grid(points, 0.1);
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d query(u(rng), u(rng), u(rng));
    const double radius = q % 2 ? 0.1 : 0.25;
    std::vector<int> expected;
    int nearest = -1;
    for (int i = 0; i < 500; ++i) {
      const double d = (points[i] - query).norm();
      if (d > radius) continue;
      expected.push_back(i);
      if (nearest < 0 || d < (points[nearest] - query).norm()) nearest = i;
    }
    EXPECT_EQ(grid.Within(query, radius), expected);
    EXPECT_EQ(grid.Nearest(query, radius), nearest);
  }
}

}  // namespace
}  // namespace orchard::metrics
