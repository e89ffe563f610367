#include "tracking/reidentify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <map>
#include <random>
#include <set>

#include "synthetic_scene.h"
#include "tracking/frame_tracker.h"

namespace orchard::tracking {
namespace {

using testing::MakeWalk;
using testing::Sphere;
using testing::TestCamera;
using testing::Walk;

struct Session {
  Walk walk;
  std::vector<Track> tracks;
  std::vector<fusion::CameraView> views;
};

Session TrackSession(const std::vector<Sphere>& fruits, int frames,
                     const std::function<bool(int, int)>& detected) {
  Session session;
  session.walk = MakeWalk(TestCamera(), fruits, frames, detected);
  FrameTracker tracker;
  for (size_t f = 0; f < session.walk.views.size(); ++f) {
    EXPECT_TRUE(
        tracker.Step(TestCamera(), session.walk.views[f], session.walk.observations[f]).ok());
  }
  session.views = tracker.views();
  session.tracks = tracker.Finish();
  return session;
}

std::set<int> FruitsOf(const Track& track, const Walk& walk) {
  std::set<int> fruits;
  for (const fusion::Observation& o : track.observations) {
    fruits.insert(walk.truth[o.frame][o.instance]);
  }
  return fruits;
}

// Fruit 0 is lost in frames 9-11 and re-tracked; fruits 1 and 2 are 8 cm apart (one above the
// other) and seen in the same frames; fruits 3 and 4 are 8 cm apart and seen in disjoint frames
// (3 until frame 12, 4 from frame 14).
std::vector<Sphere> Scene() {
  return {{{0.30, -0.20, 1.20}, 0.035},
          {{0.60, -0.04, 1.20}, 0.035},
          {{0.60, 0.04, 1.20}, 0.035},
          {{0.95, 0.20, 1.20}, 0.035},
          {{0.95, 0.28, 1.20}, 0.035}};
}

bool SceneDetected(int fruit, int frame) {
  if (fruit == 0) return frame < 9 || frame > 11;
  if (fruit == 3) return frame <= 12;
  if (fruit == 4) return frame >= 14;
  return true;
}

TEST(ReidentifyTest, MergesTheRetrackedFruitOnly) {
  const Session session = TrackSession(Scene(), 30, SceneDetected);
  // 0 split in two, 1, 2, 3, 4.
  ASSERT_EQ(session.tracks.size(), 6u);
  int64_t first_of_zero = -1, second_of_zero = -1;
  for (const Track& t : session.tracks) {
    ASSERT_EQ(FruitsOf(t, session.walk).size(), 1u);
    if (*FruitsOf(t, session.walk).begin() != 0) continue;
    (first_of_zero < 0 ? first_of_zero : second_of_zero) = t.id;
  }
  ASSERT_GE(second_of_zero, 0);

  const absl::StatusOr<ReidResult> result = Reidentify(TestCamera(), session.views, session.tracks);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->tracks.size(), 5u);
  for (const Track& t : result->tracks) {
    EXPECT_EQ(FruitsOf(t, session.walk).size(), 1u) << "track " << t.id << " mixes fruits";
    for (size_t k = 1; k < t.observations.size(); ++k) {
      EXPECT_LT(t.observations[k - 1].frame, t.observations[k].frame);
    }
  }
  const ReidReport& report = result->report;
  EXPECT_EQ(report.tracks_in, 6);
  EXPECT_EQ(report.tracks_out, 5);
  EXPECT_EQ(report.merges, 1);
  ASSERT_EQ(report.merged.size(), 1u);
  EXPECT_EQ(report.merged[0], std::make_pair(first_of_zero, second_of_zero));
  // Pairs within 10 cm: the two halves of 0, 1-2 (sharing frames), 3-4 (disjoint, IoU ~0).
  EXPECT_EQ(report.pairs_within_distance, 3);
  EXPECT_EQ(report.pairs_sharing_frames, 1);
  EXPECT_EQ(report.pairs_tested, 2);
  EXPECT_EQ(report.pairs_above_iou, 1);

  // Neighbours in disjoint frames: the footprints barely touch.
  const Track* three = nullptr;
  const Track* four = nullptr;
  for (const Track& t : session.tracks) {
    const int fruit = *FruitsOf(t, session.walk).begin();
    if (fruit == 3) three = &t;
    if (fruit == 4) four = &t;
  }
  ASSERT_TRUE(three && four);
  const std::optional<double> iou = ReidIoU(TestCamera(), session.views, *three, *four);
  ASSERT_TRUE(iou.has_value());
  EXPECT_LT(*iou, 0.05);
}

TEST(ReidentifyTest, IdentityCheckRefusesFootprintsWhoseMasksLieElsewhere) {
  Session session = TrackSession(Scene(), 30, SceneDetected);
  ReidOptions checked;
  checked.max_lateral_m = 0.02;
  absl::StatusOr<ReidResult> result =
      Reidentify(TestCamera(), session.views, session.tracks, checked);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->report.merges, 1) << "the re-tracked fruit's masks lie on its position";
  EXPECT_EQ(result->report.pairs_refused_lateral, 0);

  // The second half of fruit 0 keeps its points, but its masks now sit 5 cm (at 1.2 m) to the
  // side: another fruit's masks that took this fruit's points.
  const double shift_px = 0.05 * TestCamera().fx / 1.2;
  Track* later = nullptr;
  for (Track& t : session.tracks) {
    if (*FruitsOf(t, session.walk).begin() == 0 && t.first_frame() > 11) later = &t;
  }
  ASSERT_NE(later, nullptr);
  for (fusion::Observation& o : later->observations) o.pixel_centroid.x() += shift_px;
  result = Reidentify(TestCamera(), session.views, session.tracks, checked);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->report.merges, 0);
  EXPECT_EQ(result->report.pairs_refused_lateral, 1);
  result = Reidentify(TestCamera(), session.views, session.tracks);  // off by default
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->report.merges, 1);
  // Only pairs whose shorter track has at most lateral_max_observations get the check.
  size_t shorter = later->observations.size();
  for (const Track& t : session.tracks) {
    if (*FruitsOf(t, session.walk).begin() == 0 && &t != later) {
      shorter = std::min(shorter, t.observations.size());
    }
  }
  ASSERT_GE(shorter, 2u);
  checked.lateral_max_observations = static_cast<int>(shorter) - 1;
  result = Reidentify(TestCamera(), session.views, session.tracks, checked);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->report.merges, 1);
  EXPECT_EQ(result->report.pairs_refused_lateral, 0);
  checked.lateral_max_observations = static_cast<int>(shorter);
  result = Reidentify(TestCamera(), session.views, session.tracks, checked);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->report.merges, 0);
  EXPECT_EQ(result->report.pairs_refused_lateral, 1);
  checked.lateral_max_observations = -1;
  EXPECT_FALSE(Reidentify(TestCamera(), session.views, session.tracks, checked).ok());
  checked.lateral_max_observations = 0;
  checked.max_lateral_m = -0.01;
  EXPECT_FALSE(Reidentify(TestCamera(), session.views, session.tracks, checked).ok());
}

TEST(ReidentifyTest, DisabledOrFarPositionsLeaveTracksAlone) {
  const Session session = TrackSession(Scene(), 30, SceneDetected);
  ReidOptions disabled;
  disabled.enabled = false;
  absl::StatusOr<ReidResult> result =
      Reidentify(TestCamera(), session.views, session.tracks, disabled);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->tracks.size(), session.tracks.size());
  EXPECT_EQ(result->report.merges, 0);

  std::vector<Eigen::Vector3d> far_apart;
  for (size_t k = 0; k < session.tracks.size(); ++k) {
    far_apart.emplace_back(static_cast<double>(k), 0.0, 0.0);
  }
  result = Reidentify(TestCamera(), session.views, session.tracks, {}, far_apart);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->tracks.size(), session.tracks.size());
  EXPECT_EQ(result->report.pairs_within_distance, 0);

  far_apart.pop_back();
  EXPECT_FALSE(Reidentify(TestCamera(), session.views, session.tracks, {}, far_apart).ok());
  ReidOptions bad;
  bad.max_distance_m = 0.0;
  EXPECT_FALSE(Reidentify(TestCamera(), session.views, session.tracks, bad).ok());
}

TEST(ReidentifyTest, MergesKeepFrameSetsDisjoint) {
  // One fruit as three tracks: A (frames 0-3), B (5-8) and a duplicate C (2-4) that overlaps A.
  // A-B and B-C pass both conditions; once one merges, the other would join overlapping frames.
  const std::vector<Sphere> one = {{{0.2, 0.0, 1.2}, 0.035}};
  const Walk walk = MakeWalk(TestCamera(), one, 10, [](int, int) { return true; });
  auto track_of = [&](int64_t id, int first, int last) {
    Track t;
    t.id = id;
    for (int f = first; f <= last; ++f) t.observations.push_back(walk.observations[f][0]);
    return t;
  };
  const std::vector<Track> tracks = {track_of(0, 0, 3), track_of(1, 5, 8), track_of(2, 2, 4)};
  const absl::StatusOr<ReidResult> result = Reidentify(TestCamera(), walk.views, tracks);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->report.pairs_within_distance, 3);
  EXPECT_EQ(result->report.pairs_sharing_frames, 1);
  EXPECT_EQ(result->report.pairs_above_iou, 2);
  EXPECT_EQ(result->report.merges, 1);
  EXPECT_EQ(result->report.merges_blocked_by_frames, 1);
  ASSERT_EQ(result->tracks.size(), 2u);
  for (const Track& t : result->tracks) {
    const std::vector<int64_t> frames = FrameSet(t);
    EXPECT_EQ(frames.size(), t.observations.size()) << "a frame appears twice in track " << t.id;
  }
}

TEST(ReidentifyTest, NeighbourSearchScalesAndFindsEveryPair) {
  // 5000 single-observation tracks spread over 40 m x 3 m (negative coordinates included).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-20.0, 20.0), z(-1.5, 1.5);
  std::vector<Track> tracks;
  std::vector<Eigen::Vector3d> positions;
  std::vector<fusion::CameraView> views;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d p(x(rng), 0.1 * z(rng), 1.2 + z(rng));
    Track t;
    t.id = i;
    fusion::Observation o;
    o.frame = i;
    o.points_map = {p.cast<float>(), (p + Eigen::Vector3d(0.01, 0.0, 0.0)).cast<float>()};
    o.centroid_map = p;
    t.observations.push_back(o);
    tracks.push_back(t);
    positions.push_back(p);
    views.push_back(testing::ViewAt(i, 0.0, 0.0));
  }
  int64_t brute_force = 0;
  for (size_t i = 0; i < positions.size(); ++i) {
    for (size_t j = i + 1; j < positions.size(); ++j) {
      brute_force += (positions[i] - positions[j]).norm() <= 0.10 ? 1 : 0;
    }
  }
  ASSERT_GT(brute_force, 100);
  const absl::StatusOr<ReidResult> result = Reidentify(TestCamera(), views, tracks);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->report.pairs_within_distance, brute_force);
  EXPECT_EQ(result->report.pairs_tested, brute_force);

  ReidOptions threaded;
  threaded.threads = 0;
  EXPECT_FALSE(Reidentify(TestCamera(), views, tracks, threaded).ok());
}

TEST(ReidentifyTest, ThreadsGiveTheSameMerges) {
  // 40 fruits 5 cm apart in two staggered lines, each lost in frames 9-11 and re-tracked.
  std::vector<Sphere> fruits;
  for (int i = 0; i < 40; ++i) {
    fruits.push_back({{0.0 + 0.025 * i, i % 2 == 0 ? -0.1 : 0.1, 1.2}, 0.02});
  }
  const Session session =
      TrackSession(fruits, 24, [](int, int frame) { return frame < 9 || frame > 11; });
  const absl::StatusOr<ReidResult> one = Reidentify(TestCamera(), session.views, session.tracks);
  ASSERT_TRUE(one.ok());
  ASSERT_GT(one->report.pairs_tested, 64);
  ASSERT_GT(one->report.merges, 10);
  ReidOptions threaded;
  threaded.threads = 3;
  const absl::StatusOr<ReidResult> three =
      Reidentify(TestCamera(), session.views, session.tracks, threaded);
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three->report.pairs_tested, one->report.pairs_tested);
  EXPECT_EQ(three->report.pairs_above_iou, one->report.pairs_above_iou);
  EXPECT_EQ(three->report.merged, one->report.merged);
  EXPECT_EQ(three->tracks.size(), one->tracks.size());
}

// Pruning by bounding balls must not change a merge, nor drop a pair with any footprint
// overlap: with min_iou 0 every pair of non-zero IoU is a candidate, pruned or not.
TEST(ReidentifyTest, PruningByBoundsChangesNoCandidate) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(0.0, 1.2), y(-0.3, 0.3), z(0.9, 1.6), r(0.01, 0.04);
  std::vector<Sphere> fruits;
  for (int i = 0; i < 60; ++i) fruits.push_back({{x(rng), y(rng), z(rng)}, r(rng)});
  const Session session = TrackSession(
      fruits, 24, [](int fruit, int frame) { return frame < 8 + fruit % 4 || frame > 11; });
  ReidOptions off;
  off.max_distance_m = 0.4;
  off.min_iou = 0.0;
  off.prune_by_bounds = false;
  ReidOptions on = off;
  on.prune_by_bounds = true;
  const absl::StatusOr<ReidResult> plain =
      Reidentify(TestCamera(), session.views, session.tracks, off);
  const absl::StatusOr<ReidResult> pruned =
      Reidentify(TestCamera(), session.views, session.tracks, on);
  ASSERT_TRUE(plain.ok() && pruned.ok());
  EXPECT_EQ(plain->report.pairs_pruned, 0);
  EXPECT_GT(pruned->report.pairs_pruned, plain->report.pairs_tested / 4);
  EXPECT_EQ(pruned->report.pairs_tested, plain->report.pairs_tested);
  EXPECT_EQ(pruned->report.pairs_above_iou, plain->report.pairs_above_iou);
  EXPECT_EQ(pruned->report.merged, plain->report.merged);
  // The reference: every pair within the gate with disjoint frames, scored by ReidIoU.
  int64_t tested = 0, above = 0;
  for (size_t i = 0; i < session.tracks.size(); ++i) {
    for (size_t j = i + 1; j < session.tracks.size(); ++j) {
      const Track& a = session.tracks[i];
      const Track& b = session.tracks[j];
      if ((*MeanCentroid(a) - *MeanCentroid(b)).norm() > off.max_distance_m) continue;
      const std::vector<int64_t> fa = FrameSet(a), fb = FrameSet(b);
      std::vector<int64_t> shared;
      std::set_intersection(fa.begin(), fa.end(), fb.begin(), fb.end(), std::back_inserter(shared));
      if (!shared.empty()) continue;
      ++tested;
      const std::optional<double> iou = ReidIoU(TestCamera(), session.views, a, b, off);
      above += iou && *iou > off.min_iou;
    }
  }
  EXPECT_EQ(plain->report.pairs_tested, tested);
  EXPECT_EQ(plain->report.pairs_above_iou, above);
  EXPECT_GT(above, 100);

  on.min_iou = off.min_iou = 0.1;
  const absl::StatusOr<ReidResult> a = Reidentify(TestCamera(), session.views, session.tracks, off);
  const absl::StatusOr<ReidResult> b = Reidentify(TestCamera(), session.views, session.tracks, on);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_GT(a->report.merges, 20);
  EXPECT_EQ(b->report.merged, a->report.merged);
}

}  // namespace
}  // namespace orchard::tracking
