// End-to-end metric cases whose right answer is known by hand: perfect, one miss, one swap, one
// double count, a frame error recovered by the rigid alignment, per-batch arithmetic.
#include "metrics/evaluate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/unit/metrics/orchard_fixture.h"

namespace orchard::metrics {
namespace {

using testing::MakeOrchard;
using testing::PerfectEstimate;

EvalReport EvaluateOk(const GroundTruth& truth, const EstimatedMap& map,
                      const EvalOptions& options = {}) {
  absl::StatusOr<EvalReport> report = Evaluate(truth, map, options);
  EXPECT_TRUE(report.ok()) << report.status();
  return report.ok() ? *report : EvalReport{};
}

EstimatedFruit* FindFruit(EstimatedMap& map, int session, const std::string& truth_id) {
  for (EstimatedFruit& f : map.sessions[session].fruits) {
    if (f.identity == "I_" + truth_id) return &f;
  }
  return nullptr;
}

TEST(EvaluateTest, PerfectEstimateScoresPerfectly) {
  const GroundTruth truth = MakeOrchard(6, 6, 3);  // 36 fruits per session
  const EvalReport r = EvaluateOk(truth, PerfectEstimate(truth));
  ASSERT_EQ(r.sessions.size(), 3u);
  for (const SessionEval& s : r.sessions) {
    EXPECT_EQ(s.estimated, 36);
    EXPECT_EQ(s.truth_observable, 36);
    EXPECT_EQ(s.matched, 36);
    EXPECT_EQ(s.matched_observable, 36);
    EXPECT_EQ(s.counts.total.abs_error, 0);
    EXPECT_DOUBLE_EQ(*s.counts.total.abs_error_percent, 0.0);
    ASSERT_EQ(s.counts.batches.size(), 2u);
    EXPECT_EQ(s.counts.batches[0].trees, (std::vector<std::string>{"T1", "T2", "T3"}));
    EXPECT_EQ(s.counts.batches[0].count.truth, 18);
    EXPECT_EQ(s.counts.trees_from_position, 0);
    EXPECT_EQ(s.size_abs_error_cm.count, 36);
    EXPECT_NEAR(s.size_abs_error_cm.mean, 0.0, 1e-9);
    EXPECT_EQ(s.position_error_m.count, 36);
    EXPECT_LT(s.position_error_m.max, 1e-9);
    EXPECT_LT(s.alignment_mean_shift_m, 1e-9);
  }
  EXPECT_EQ(r.count.estimated, 108);
  EXPECT_EQ(r.count.truth, 108);
  EXPECT_EQ(r.batches.abs_error.count, 6);
  EXPECT_DOUBLE_EQ(r.batches.abs_error.mean, 0.0);
  ASSERT_EQ(r.pairs.size(), 2u);
  for (const SessionPairEval& p : r.pairs) {
    EXPECT_EQ(p.score.predicted_links, 36);
    EXPECT_EQ(p.score.tp, 36);
    EXPECT_EQ(p.score.fp, 0);
    EXPECT_EQ(p.score.fn, 0);
    EXPECT_DOUBLE_EQ(*p.score.precision, 1.0);
    EXPECT_DOUBLE_EQ(*p.score.f1, 1.0);
  }
  EXPECT_EQ(r.pairs[0].from_session, "S1");
  EXPECT_EQ(r.pairs[1].to_date, "2024-07-19");
  EXPECT_DOUBLE_EQ(*r.mean_precision, 1.0);
  EXPECT_DOUBLE_EQ(*r.mean_recall, 1.0);
  EXPECT_DOUBLE_EQ(*r.mean_f1, 1.0);
  EXPECT_TRUE(r.notes.empty());
}

TEST(EvaluateTest, OneMissCountsOneAndBreaksNoLink) {
  const GroundTruth truth = MakeOrchard(6, 6, 2);
  EstimatedMap map = PerfectEstimate(truth);
  auto& fruits = map.sessions[1].fruits;
  fruits.erase(std::find_if(fruits.begin(), fruits.end(),
                            [](const EstimatedFruit& f) { return f.identity == "I_F2_4"; }));
  const EvalReport r = EvaluateOk(truth, map);
  const SessionEval& s = r.sessions[1];
  EXPECT_EQ(s.counts.total.estimated, 35);
  EXPECT_EQ(s.counts.total.error, -1);
  EXPECT_NEAR(*s.counts.total.abs_error_percent, 100.0 / 36.0, 1e-12);
  EXPECT_EQ(s.counts.batches[0].count.abs_error, 1);  // T2 is in T1-T3
  EXPECT_EQ(s.counts.batches[1].count.abs_error, 0);
  EXPECT_DOUBLE_EQ(s.batches.abs_error.mean, 0.5);
  EXPECT_DOUBLE_EQ(s.batches.abs_error.std, 0.5);
  EXPECT_DOUBLE_EQ(s.batches.mean_truth, 18.0);
  EXPECT_NEAR(*s.batches.mean_abs_error_percent, 100.0 * 0.5 / 18.0, 1e-12);
  EXPECT_EQ(s.matched, 35);
  // Overall: 71 estimated against 72.
  EXPECT_EQ(r.count.error, -1);
  EXPECT_NEAR(*r.count.abs_error_percent, 100.0 / 72.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.batches.abs_error.mean, 0.25);  // errors 0, 0, 1, 0
  // The missed fruit is not matched in session 1, so it is no true link: nothing is wrong.
  const AssociationScore& a = r.pairs[0].score;
  EXPECT_EQ(a.predicted_links, 35);
  EXPECT_EQ(a.true_links, 35);
  EXPECT_EQ(a.tp, 35);
  EXPECT_EQ(a.fp, 0);
  EXPECT_EQ(a.fn, 0);
}

TEST(EvaluateTest, OneSwapIsTwoFalsePositivesAndTwoFalseNegatives) {
  const GroundTruth truth = MakeOrchard(6, 6, 3);
  EstimatedMap map = PerfectEstimate(truth);
  EstimatedFruit* a = FindFruit(map, 1, "F3_0");
  EstimatedFruit* b = FindFruit(map, 1, "F3_1");
  ASSERT_TRUE(a && b);
  std::swap(a->identity, b->identity);
  const EvalReport r = EvaluateOk(truth, map);
  ASSERT_EQ(r.pairs.size(), 2u);
  // Both pairs touch session 1: the two swapped fruits are wrongly linked on each side.
  for (const SessionPairEval& p : r.pairs) {
    EXPECT_EQ(p.score.predicted_links, 36);
    EXPECT_EQ(p.score.tp, 34);
    EXPECT_EQ(p.score.fp, 2);
    EXPECT_EQ(p.score.fn, 2);
    EXPECT_DOUBLE_EQ(*p.score.precision, 34.0 / 36.0);
    EXPECT_DOUBLE_EQ(*p.score.recall, 34.0 / 36.0);
    EXPECT_DOUBLE_EQ(*p.score.f1, 34.0 / 36.0);
  }
  EXPECT_DOUBLE_EQ(*r.mean_precision, 34.0 / 36.0);
  // Counts, sizes and positions do not see identities.
  EXPECT_EQ(r.count.abs_error, 0);
  EXPECT_NEAR(r.size_abs_error_cm.max, 0.0, 1e-9);
}

TEST(EvaluateTest, OneDoubleCountIsOneTooManyAndAnUnmatchedLink) {
  const GroundTruth truth = MakeOrchard(6, 6, 2);
  EstimatedMap map = PerfectEstimate(truth);
  // The fruit F4_2 is counted twice in both sessions, the copies 4 cm beside it, and the service
  // linked the two copies.
  for (int s = 0; s < 2; ++s) {
    const TruthFruit& f = truth.sessions[s].fruits[3 * 6 + 2];
    ASSERT_EQ(f.id, "F4_2");
    const Eigen::Vector3d copy_world = f.position + Eigen::Vector3d(0.0, 0.04, 0.0);
    map.sessions[s].fruits.push_back({"copy" + std::to_string(s),
                                      truth.sessions[s].world_from_odom.inverse() * copy_world,
                                      0.09, "T4", "I_copy"});
  }
  const EvalReport r = EvaluateOk(truth, map);
  for (const SessionEval& s : r.sessions) {
    EXPECT_EQ(s.counts.total.error, 1);
    EXPECT_EQ(s.counts.batches[1].count.error, 1);    // T4-T6
    EXPECT_EQ(s.matched, 36);                         // the copy is the farther one: unmatched
    EXPECT_NEAR(s.size_abs_error_cm.max, 0.0, 1e-9);  // its 9 cm diameter is not counted
  }
  EXPECT_DOUBLE_EQ(r.batches.abs_error.mean, 0.5);
  const AssociationScore& a = r.pairs[0].score;
  EXPECT_EQ(a.predicted_links, 37);
  EXPECT_EQ(a.tp, 36);
  EXPECT_EQ(a.fp, 1);
  EXPECT_EQ(a.fn, 0);
  EXPECT_DOUBLE_EQ(*a.precision, 36.0 / 37.0);
  EXPECT_DOUBLE_EQ(*a.recall, 1.0);
  EXPECT_DOUBLE_EQ(*a.f1, 72.0 / 73.0);
}

// The session's map is off by a rotation of 1.5 degrees about a point of the row and a shift
// of 20 cm: twice the 10 cm gate, so world_from_odom alone matches almost nothing.
EstimatedMap WithFrameError(const GroundTruth& truth, int session) {
  EstimatedMap map = PerfectEstimate(truth);
  Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
  error.translate(Eigen::Vector3d(2.5, 0.5, 1.0));
  error.rotate(Eigen::AngleAxisd(1.5 * M_PI / 180.0, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()));
  error.translate(-Eigen::Vector3d(2.5, 0.5, 1.0));
  error.pretranslate(Eigen::Vector3d(0.15, -0.13, 0.0));
  const Eigen::Isometry3d& world_from_odom = truth.sessions[session].world_from_odom;
  for (EstimatedFruit& f : map.sessions[session].fruits) {
    f.position = world_from_odom.inverse() * error * world_from_odom * f.position;
  }
  return map;
}

TEST(EvaluateTest, RigidAlignmentRecoversAFrameError) {
  const GroundTruth truth = MakeOrchard(6, 6, 2);
  const EstimatedMap map = WithFrameError(truth, 1);
  const EvalReport r = EvaluateOk(truth, map);
  const SessionEval& s = r.sessions[1];
  EXPECT_LT(s.matched_without_refinement, 4);
  EXPECT_TRUE(s.alignment_refined);
  EXPECT_GE(s.alignment_rounds, 1);
  EXPECT_EQ(s.alignment_pairs, 36);
  EXPECT_EQ(s.matched, 36);
  EXPECT_LT(s.position_error_m.max, 1e-6);
  EXPECT_NEAR(s.alignment_rotation_deg, 1.5, 1e-6);
  EXPECT_GT(s.alignment_mean_shift_m, 0.18);
  EXPECT_DOUBLE_EQ(*r.pairs[0].score.f1, 1.0);
  // Session 0 had no error: its correction stays (numerically) the identity.
  EXPECT_LT(r.sessions[0].alignment_mean_shift_m, 1e-9);

  EvalOptions plain;
  plain.match.refine_alignment = false;
  const EvalReport p = EvaluateOk(truth, map, plain);
  EXPECT_FALSE(p.sessions[1].alignment_refined);
  EXPECT_EQ(p.sessions[1].matched, p.sessions[1].matched_without_refinement);
  EXPECT_LT(p.sessions[1].matched, 4);
  // Unmatched fruits are not linked truths: the links are false positives.
  EXPECT_LT(*p.pairs[0].score.precision, 0.3);
}

TEST(EvaluateTest, DriftingMapStillMatches) {
  // Not rigid: a 15 cm offset plus an error growing along the row (0.5 % of the distance and a
  // sag of 1 cm per 3 m), as odometry drift does. The rigid correction takes the offset and most
  // of the drift; what is left stays within the gate.
  const GroundTruth truth = MakeOrchard(10, 6, 1);
  EstimatedMap map = PerfectEstimate(truth);
  const Eigen::Isometry3d& world_from_odom = truth.sessions[0].world_from_odom;
  for (EstimatedFruit& f : map.sessions[0].fruits) {
    Eigen::Vector3d w = world_from_odom * f.position;
    const double along = w.x();
    w += Eigen::Vector3d(0.1 + 0.005 * along, -0.11 + 0.004 * along, -along / 300.0);
    f.position = world_from_odom.inverse() * w;
  }
  const EvalReport r = EvaluateOk(truth, map);
  const SessionEval& s = r.sessions[0];
  EXPECT_LT(s.matched_without_refinement, 15);
  EXPECT_TRUE(s.alignment_refined);
  EXPECT_EQ(s.matched, 60);
  EXPECT_LT(s.position_error_m.max, 0.03);
  EXPECT_EQ(s.counts.total.abs_error, 0);
}

TEST(EvaluateTest, NoisyPositionsGiveTheirErrors) {
  const GroundTruth truth = MakeOrchard(4, 6, 1);
  EstimatedMap map = PerfectEstimate(truth);
  // Fruit k of each tree is 1 cm * (k + 1) off along the odometry x axis, alternating sign so the
  // alignment has no net shift to absorb.
  for (size_t i = 0; i < map.sessions[0].fruits.size(); ++i) {
    const int k = static_cast<int>(i % 6);
    const double sign = (i / 6) % 2 == 0 ? 1.0 : -1.0;
    map.sessions[0].fruits[i].position.x() += sign * 0.01 * (k + 1);
  }
  EvalOptions options;
  options.match.refine_alignment = false;
  const EvalReport r = EvaluateOk(truth, map, options);
  EXPECT_EQ(r.position_error_m.count, 24);
  EXPECT_NEAR(r.position_error_m.median, 0.035, 1e-9);  // errors 1..6 cm, four times
  EXPECT_NEAR(r.position_error_m.mean, 0.035, 1e-9);
  EXPECT_NEAR(r.position_error_m.max, 0.06, 1e-9);
}

TEST(EvaluateTest, SizeErrorsOverMatchedSizedFruits) {
  const GroundTruth truth = MakeOrchard(2, 3, 1);  // 6 fruits, true diameter 5.0 cm
  EstimatedMap map = PerfectEstimate(truth);
  auto& f = map.sessions[0].fruits;
  f[0].diameter_m = 0.055;  // +0.5 cm
  f[1].diameter_m = 0.040;  // -1.0 cm
  f[2].diameter_m.reset();  // not sized
  const EvalReport r = EvaluateOk(truth, map);
  EXPECT_EQ(r.sessions[0].matched_without_diameter, 1);
  EXPECT_EQ(r.size_abs_error_cm.count, 5);
  EXPECT_NEAR(r.size_abs_error_cm.mean, 1.5 / 5.0, 1e-9);
  // Values 0.5, 1, 0, 0, 0: population std.
  const double mean = 0.3;
  const double var = ((0.5 - mean) * (0.5 - mean) + (1 - mean) * (1 - mean) + 3 * mean * mean) / 5;
  EXPECT_NEAR(r.size_abs_error_cm.std, std::sqrt(var), 1e-9);
}

TEST(EvaluateTest, PerBatchArithmetic) {
  const GroundTruth truth = MakeOrchard(7, 3, 1);  // T1..T7, 3 fruits each
  EstimatedMap map = PerfectEstimate(truth);
  auto& fruits = map.sessions[0].fruits;
  // T1: two missed. T5: one extra far from any fruit (tree given). T7: one missed.
  // T4: one estimate has no tree and sits at T4: the nearest tree decides.
  fruits.erase(fruits.begin(), fruits.begin() + 2);
  fruits.erase(std::find_if(fruits.begin(), fruits.end(),
                            [](const EstimatedFruit& f) { return f.identity == "I_F7_0"; }));
  fruits.push_back({"extra", Eigen::Vector3d(100, 100, 100), std::nullopt, "T5", ""});
  FindFruit(map, 0, "F4_1")->tree = "";
  EvalOptions options;
  const EvalReport r3 = EvaluateOk(truth, map, options);
  const SessionCounts& c3 = r3.sessions[0].counts;
  ASSERT_EQ(c3.batches.size(), 3u);  // T1-T3, T4-T6, T7
  EXPECT_EQ(c3.batches[2].trees, (std::vector<std::string>{"T7"}));
  EXPECT_EQ(c3.batches[0].count.error, -2);
  EXPECT_EQ(c3.batches[1].count.error, 1);
  EXPECT_EQ(c3.batches[2].count.error, -1);
  EXPECT_EQ(c3.trees_from_position, 1);
  EXPECT_EQ(c3.total.error, -2);  // 21 true, 19 estimated
  const BatchSummary& b3 = r3.sessions[0].batches;
  EXPECT_DOUBLE_EQ(b3.abs_error.mean, 4.0 / 3.0);
  EXPECT_NEAR(b3.abs_error.std, std::sqrt(2.0 / 9.0), 1e-12);
  EXPECT_DOUBLE_EQ(b3.mean_truth, 7.0);  // 9, 9, 3
  EXPECT_NEAR(*b3.mean_abs_error_percent, 100.0 * (4.0 / 3.0) / 7.0, 1e-12);

  options.count.batch_size = 2;  // T1-T2, T3-T4, T5-T6, T7
  const EvalReport r2 = EvaluateOk(truth, map, options);
  const SessionCounts& c2 = r2.sessions[0].counts;
  ASSERT_EQ(c2.batches.size(), 4u);
  EXPECT_EQ(c2.batches[0].count.error, -2);
  EXPECT_EQ(c2.batches[1].count.error, 0);
  EXPECT_EQ(c2.batches[2].count.error, 1);
  EXPECT_EQ(c2.batches[3].count.error, -1);
  EXPECT_DOUBLE_EQ(r2.sessions[0].batches.abs_error.mean, 1.0);
  EXPECT_DOUBLE_EQ(r2.sessions[0].batches.abs_error.std, std::sqrt(0.5));
}

TEST(EvaluateTest, SessionsPairByDate) {
  const GroundTruth truth = MakeOrchard(3, 3, 3);
  EstimatedMap map = PerfectEstimate(truth);
  // The export lists sessions in another order and lacks the middle one.
  std::swap(map.sessions[0], map.sessions[2]);
  map.sessions.erase(map.sessions.begin() + 1);
  for (EstimatedSession& s : map.sessions) {
    for (EstimatedFruit& f : s.fruits) f.identity.clear();
  }
  const EvalReport r = EvaluateOk(truth, map);
  ASSERT_EQ(r.sessions.size(), 2u);
  EXPECT_EQ(r.sessions[0].date, "2024-06-12");
  EXPECT_EQ(r.sessions[0].session, "S1");
  EXPECT_EQ(r.sessions[1].session, "S3");
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("2024-07-04"), std::string::npos);
  ASSERT_EQ(r.pairs.size(), 1u);  // S1 -> S3, the consecutive evaluated sessions
  EXPECT_EQ(r.pairs[0].score.predicted_links, 0);
  EXPECT_EQ(r.pairs[0].score.fn, 9);
  EXPECT_FALSE(r.pairs[0].score.precision.has_value());
  EXPECT_DOUBLE_EQ(*r.pairs[0].score.recall, 0.0);
  EXPECT_DOUBLE_EQ(*r.pairs[0].score.f1, 0.0);
  EXPECT_FALSE(r.mean_precision.has_value());

  map.sessions[0].date = "2025-01-01";
  const absl::StatusOr<EvalReport> unknown = Evaluate(truth, map, {});
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("2025-01-01"), absl::string_view::npos);

  map.sessions[0].date = map.sessions[1].date;
  EXPECT_EQ(Evaluate(truth, map, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(EvaluateTest, InvalidOptionsAreRejected) {
  const GroundTruth truth = MakeOrchard(1, 1, 1);
  EvalOptions options;
  options.count.batch_size = 0;
  EXPECT_EQ(Evaluate(truth, PerfectEstimate(truth), options).status().code(),
            absl::StatusCode::kInvalidArgument);
  options = {};
  options.match.gate_m = -0.1;
  EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
  options = {};
  options.match.alignment_gate_m = 0.05;  // below the gate
  EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(EvalOptions{}.Validate().ok());
}

}  // namespace
}  // namespace orchard::metrics
