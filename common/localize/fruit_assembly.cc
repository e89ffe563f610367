#include "localize/fruit_assembly.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/base/median.h"
#include "common/base/status_macros.h"
#include "localize/tree_step.h"
#include "refinement/reprojection_refinement.h"
#include "sizing/one_sphere.h"
#include "sizing/size_estimate.h"
#include "tracking/count_rule.h"
#include "tracking/fragment_merge.h"
#include "tracking/miss_rate.h"
#include "tracking/reidentify.h"
#include "tracking/sphere_merge.h"
#include "tracking/visibility_rule.h"

namespace orchard::localize {
namespace {

using Clock = std::chrono::steady_clock;

class StageTimer {
 public:
  StageTimer(LocalizeSummary* summary, const StageCallback& callback)
      : summary_(summary), callback_(callback) {}
  ~StageTimer() { Close(); }
  absl::Status Begin(const std::string& name, double fraction) {
    Close();
    name_ = name;
    start_ = Clock::now();
    return callback_ ? callback_(name, fraction) : absl::OkStatus();
  }
  void Close() {
    if (name_.empty()) return;
    summary_->stage_seconds[name_] += std::chrono::duration<double>(Clock::now() - start_).count();
    name_.clear();
  }

 private:
  LocalizeSummary* summary_;
  const StageCallback& callback_;
  std::string name_;
  Clock::time_point start_;
};

// The median of the steps between consecutive processed frames with time between them, as
// `step(previous, current, dt)`; 0 when there is none.
template <typename Step>
double MedianStep(const std::vector<fusion::CameraView>& views, Step step) {
  std::vector<double> v;
  for (size_t i = 1; i < views.size(); ++i) {
    const double dt = views[i].stamp_s - views[i - 1].stamp_s;
    if (dt > 0.0) v.push_back(step(views[i - 1], views[i], dt));
  }
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Median frame rate of the processed frames; 0 when fewer than two.
double FrameRateHz(const std::vector<fusion::CameraView>& views) {
  const double dt = MedianStep(views, [](const auto&, const auto&, double d) { return d; });
  return dt > 0.0 ? 1.0 / dt : 0.0;
}

// Median speed of the camera between processed frames; 0 when fewer than two.
double WalkSpeedMps(const std::vector<fusion::CameraView>& views) {
  return MedianStep(views, [](const fusion::CameraView& a, const fusion::CameraView& b, double dt) {
    return (b.map_from_camera.translation() - a.map_from_camera.translation()).norm() / dt;
  });
}

FruitObservationSummary Summarize(const fusion::Observation& o) {
  FruitObservationSummary s;
  s.frame = o.frame;
  s.stamp_s = o.stamp_s;
  s.box_x0 = o.box.x;
  s.box_y0 = o.box.y;
  s.box_x1 = o.box.x + o.box.width;
  s.box_y1 = o.box.y + o.box.height;
  s.u = o.pixel_centroid.x();
  s.v = o.pixel_centroid.y();
  return s;
}

absl::StatusOr<std::vector<tracking::Track>> CountAndMerge(const LocalizeOptions& options,
                                                           AssemblyInput& input,
                                                           LocalizeSummary& summary,
                                                           StageTimer& timer) {
  std::vector<tracking::Track> tracks = std::move(input.tracks);
  // The session's fruit size, from all its masks (merging tracks does not change them).
  summary.median_mask_px = tracking::MedianMaskDiameterPx(tracks);
  summary.median_apparent_diameter_m = tracking::MedianApparentDiameterM(tracks, input.camera.fx);
  summary.small_fruit_rules =
      options.small_fruit.max_session_diameter_m > 0.0 &&
      summary.median_apparent_diameter_m > 0.0 &&
      summary.median_apparent_diameter_m <= options.small_fruit.max_session_diameter_m;
  const double rate = FrameRateHz(input.views);
  summary.walk_speed_mps = WalkSpeedMps(input.views);
  // The count rule's rate: the camera's, and more for a slow walk (CountRuleOptions).
  const double count_rate = tracking::CountRate(options.count, rate, summary.walk_speed_mps);
  auto reid = [&]() -> absl::Status {
    ORCHARD_RETURN_IF_ERROR(timer.Begin("reidentify", 0.1));
    if (!options.reid.enabled) return absl::OkStatus();
    const size_t before = tracks.size();
    tracking::ReidOptions reid_options = options.EffectiveReid();
    reid_options.threads = std::max(1, options.pipeline.threads);
    ORCHARD_ASSIGN_OR_RETURN(
        tracking::ReidResult merged,
        tracking::Reidentify(input.camera, input.views, std::move(tracks), reid_options));
    tracks = std::move(merged.tracks);
    summary.tracks_merged_by_reid += static_cast<int64_t>(before - tracks.size());
    return absl::OkStatus();
  };
  // Short tracks join their nearest neighbour (tracking/fragment_merge.h), before the count.
  // The count rule's total frames apply only where the fragment merge runs.
  tracking::CountRuleOptions count_options = options.count;
  count_options.min_total_frames = 0;
  if (summary.small_fruit_rules) {
    count_options.filled_gap_frames =
        std::max(count_options.filled_gap_frames, options.small_fruit.filled_gap_frames);
  }
  auto fragments = [&]() -> absl::Status {
    const tracking::FragmentMergeOptions merge_options =
        tracking::AtFrameRate(options.fragment_merge, rate, options.count.reference_rate_hz);
    if (!tracking::FragmentMergeActive(tracks, merge_options)) return absl::OkStatus();
    count_options.min_total_frames = summary.small_fruit_rules
                                         ? options.small_fruit.min_total_frames
                                         : options.count.min_total_frames;
    tracking::CountRuleOptions passing = options.count;
    passing.filled_gap_frames = count_options.filled_gap_frames;
    std::vector<bool> is_short;
    std::vector<std::optional<Eigen::Vector3d>> centers;
    for (const tracking::Track& t : tracks) {
      is_short.push_back(tracking::IsFragment(t, tracking::PassesCountRule(t, passing, count_rate),
                                              options.fragment_merge));
      centers.push_back(tracking::MeanCentroid(t));
    }
    ORCHARD_ASSIGN_OR_RETURN(
        const tracking::FragmentMergeResult merge,
        tracking::GroupFragments(tracks, centers, is_short, options.fragment_merge, input.camera,
                                 input.views));
    std::vector<tracking::Track> out;
    for (const std::vector<int>& group : merge.groups) {
      std::vector<tracking::Track> members;
      for (int i : group) members.push_back(std::move(tracks[i]));
      out.push_back(group.size() == 1 ? std::move(members.front())
                                      : tracking::MergeTracks(std::move(members)));
    }
    tracks = std::move(out);
    summary.tracks_merged_by_fragment += merge.merges;
    summary.fragment_merges_refused_lateral += merge.merges_refused_lateral;
    return absl::OkStatus();
  };
  // The detector's miss rate; above the option's, one-frame gaps count as seen.
  auto misses = [&]() {
    const tracking::GapCounts gaps =
        tracking::CountGaps(tracks, options.missed_frames.min_observations);
    summary.estimated_miss_rate = gaps.MissRate();
    summary.miss_rate_steps = gaps.next_frame + gaps.one_missed;
    const bool judged = options.segmentation.backend == "masks" && summary.miss_rate_steps > 0 &&
                        summary.miss_rate_steps >= options.missed_frames.min_steps;
    const double from = options.missed_frames.fill_from_miss_rate;
    summary.missed_frames_filled = judged && from > 0.0 && summary.estimated_miss_rate >= from;
    summary.more_visible_frames =
        judged && summary.estimated_miss_rate < options.missed_frames.more_visible_below_miss_rate;
    if (summary.missed_frames_filled) {
      count_options.filled_gap_frames =
          std::max(count_options.filled_gap_frames, options.missed_frames.filled_gap_frames);
    }
  };
  auto count = [&]() -> absl::Status {
    ORCHARD_RETURN_IF_ERROR(timer.Begin("count", 0.3));
    ORCHARD_ASSIGN_OR_RETURN(
        tracking::CountSplit split,
        tracking::ApplyCountRule(std::move(tracks), count_options, count_rate));
    summary.tracks_dropped_by_count_rule += static_cast<int64_t>(split.dropped.size());
    summary.tracks_counted_isolated += split.report.isolated;
    tracks = std::move(split.counted);
    return absl::OkStatus();
  };
  if (options.pipeline.count_after_reid) {
    ORCHARD_RETURN_IF_ERROR(reid());
    misses();
    ORCHARD_RETURN_IF_ERROR(fragments());
    ORCHARD_RETURN_IF_ERROR(count());
  } else {
    misses();
    ORCHARD_RETURN_IF_ERROR(count());
    ORCHARD_RETURN_IF_ERROR(reid());
  }
  return tracks;
}

std::optional<Eigen::Vector3d> PositionOf(const PipelineOptions& options,
                                          const tracking::Track& track,
                                          const sizing::SizeEstimate& size) {
  std::optional<Eigen::Vector3d> position =
      options.position == "centroid" ? tracking::MeanCentroid(track) : size.center_map;
  if (!position) position = tracking::MeanCentroid(track);
  return position;
}

// Up to `max_points` of a track's gated points, spread over its observations.
std::vector<Eigen::Vector3d> SpreadPoints(const tracking::Track& track, size_t max_points) {
  size_t total = 0;
  for (const fusion::Observation& o : track.observations) total += o.points_map.size();
  const size_t stride = std::max<size_t>(1, (total + max_points - 1) / max_points);
  std::vector<Eigen::Vector3d> out;
  size_t k = 0;
  for (const fusion::Observation& o : track.observations) {
    for (const Eigen::Vector3f& p : o.points_map) {
      if (k++ % stride == 0) out.push_back(p.cast<double>());
    }
  }
  return out;
}

// The sphere merge's one-sphere test on two tracks' points (sizing/one_sphere.h): the union's
// sphere at most `one_sphere_max_diameter_ratio` x the session's median diameter, its RMS at
// most `one_sphere_max_rms_ratio` x the median RMS of the fruits' own fits.
bool OnOneSphere(const tracking::Track& a, const tracking::Track& b, double median_m,
                 double median_rms_m, const sizing::SizingOptions& sizing,
                 const tracking::SphereMergeOptions& merge) {
  if (!(median_rms_m > 0.0)) return false;
  constexpr size_t kMaxPointsPerTrack = 300;
  sizing::OneSphereLimits limits;
  limits.max_diameter_m = merge.one_sphere_max_diameter_ratio * median_m;
  limits.max_rms_m = merge.one_sphere_max_rms_ratio * median_rms_m;
  limits.min_inlier_fraction = merge.one_sphere_min_inlier_fraction;
  return sizing::TestOneSphere(SpreadPoints(a, kMaxPointsPerTrack),
                               SpreadPoints(b, kMaxPointsPerTrack), limits, sizing)
      .one;
}

// The sphere merge (tracking/sphere_merge.h) on the sized tracks, in place; merged tracks are
// sized again from all their observations.
absl::Status MergeOverlappingFruits(const LocalizeOptions& options,
                                    const tracking::SphereMergeOptions& merge_options,
                                    const AssemblyInput& input, LocalizeSummary& summary,
                                    std::vector<sizing::SizeEstimate>& sizes,
                                    std::vector<Eigen::Vector3d>& positions,
                                    std::vector<tracking::Track>& tracks) {
  std::vector<std::optional<double>> diameters;
  for (const sizing::SizeEstimate& size : sizes) diameters.push_back(size.diameter_m);
  // The LiDAR's noise on one fruit: the median residual of the fruits' own sphere fits.
  std::vector<double> rms;
  for (const sizing::SizeEstimate& size : sizes) {
    if (size.sphere_rms_m) rms.push_back(*size.sphere_rms_m);
  }
  constexpr size_t kLeastFits = 5;
  const double median_rms_m = rms.size() >= kLeastFits ? UpperMedian(std::move(rms)) : 0.0;
  const tracking::OneSphereTest one_sphere = [&](int a, int b, double median_m) {
    return OnOneSphere(tracks[a], tracks[b], median_m, median_rms_m, options.sizing, merge_options);
  };
  ORCHARD_ASSIGN_OR_RETURN(
      const tracking::SphereMergeResult merge,
      tracking::GroupOverlappingFruits(tracks, positions, diameters, input.camera.fx, merge_options,
                                       one_sphere));
  if (merge.merges == 0) return absl::OkStatus();
  std::vector<sizing::SizeEstimate> out_sizes;
  std::vector<Eigen::Vector3d> out_positions;
  std::vector<tracking::Track> out_tracks;
  for (const std::vector<int>& group : merge.groups) {
    if (group.size() == 1) {
      out_sizes.push_back(std::move(sizes[group[0]]));
      out_positions.push_back(positions[group[0]]);
      out_tracks.push_back(std::move(tracks[group[0]]));
      continue;
    }
    std::vector<tracking::Track> members;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    double weight = 0.0;
    for (int i : group) {
      const double n = static_cast<double>(tracks[i].observations.size());
      position += n * positions[i];
      weight += n;
      members.push_back(std::move(tracks[i]));
    }
    tracking::Track merged = tracking::MergeTracks(std::move(members));
    ORCHARD_ASSIGN_OR_RETURN(
        sizing::SizeEstimate size,
        sizing::EstimateSize(merged.observations, input.camera, options.sizing, input.views));
    // The members' (refined) positions, weighted by their observations.
    out_positions.push_back(weight > 0.0 ? Eigen::Vector3d(position / weight)
                                         : positions[group[0]]);
    out_sizes.push_back(std::move(size));
    out_tracks.push_back(std::move(merged));
  }
  summary.tracks_merged_by_sphere += merge.merges;
  summary.tracks_merged_by_one_sphere += merge.merges_by_one_sphere;
  sizes = std::move(out_sizes);
  positions = std::move(out_positions);
  tracks = std::move(out_tracks);
  return absl::OkStatus();
}

// The visibility rule (PipelineOptions::min_visible_fraction) on the sized tracks, in place.
void ApplyVisibilityRule(const PipelineOptions& options, const AssemblyInput& input,
                         LocalizeSummary& summary, std::vector<sizing::SizeEstimate>& sizes,
                         std::vector<Eigen::Vector3d>& positions,
                         std::vector<tracking::Track>& tracks) {
  std::vector<double> diameters;
  for (const sizing::SizeEstimate& size : sizes) {
    if (size.diameter_m) diameters.push_back(*size.diameter_m);
  }
  const double floor_m =
      tracking::DiameterFloor(std::move(diameters), options.visible_diameter_floor);
  size_t out = 0;
  for (size_t i = 0; i < tracks.size(); ++i) {
    const tracking::DiscImage image{&input.camera, &input.views, positions[i]};
    if (sizes[i].diameter_m &&
        tracking::WellSeenObservations(
            tracks[i], std::max(*sizes[i].diameter_m, floor_m), input.camera.fx,
            options.min_visible_fraction, options.visible_filled_gap_frames,
            options.visible_disc_in_image ? &image : nullptr) < options.min_visible_frames) {
      ++summary.tracks_dropped_by_visibility;
      continue;
    }
    if (out != i) {
      sizes[out] = std::move(sizes[i]);
      positions[out] = positions[i];
      tracks[out] = std::move(tracks[i]);
    }
    ++out;
  }
  sizes.resize(out);
  positions.resize(out);
  tracks.resize(out);
}

}  // namespace

absl::StatusOr<LocalizeResult> AssembleFruits(const LocalizeOptions& options, AssemblyInput input,
                                              LocalizeSummary summary, const StageCallback& stage) {
  LocalizeResult result;
  {
    StageTimer timer(&summary, stage);
    ORCHARD_ASSIGN_OR_RETURN(std::vector<tracking::Track> tracks,
                             CountAndMerge(options, input, summary, timer));

    ORCHARD_RETURN_IF_ERROR(timer.Begin("size", 0.4));
    std::vector<sizing::SizeEstimate> sizes;
    std::vector<Eigen::Vector3d> positions;
    std::vector<tracking::Track> kept;
    for (tracking::Track& track : tracks) {
      ORCHARD_ASSIGN_OR_RETURN(
          sizing::SizeEstimate size,
          sizing::EstimateSize(track.observations, input.camera, options.sizing, input.views));
      std::optional<Eigen::Vector3d> position = PositionOf(options.pipeline, track, size);
      if (!position) {
        ++summary.frames_skipped["fruit tracks without LiDAR points (no position)"];
        continue;
      }
      sizes.push_back(std::move(size));
      positions.push_back(*position);
      kept.push_back(std::move(track));
    }
    if (options.pipeline.min_visible_fraction > 0.0) {
      PipelineOptions pipeline = options.pipeline;
      if (summary.small_fruit_rules) {
        pipeline.min_visible_frames = options.small_fruit.min_visible_frames;
        pipeline.visible_filled_gap_frames =
            std::max(pipeline.visible_filled_gap_frames, options.small_fruit.filled_gap_frames);
      }
      if (summary.missed_frames_filled) {
        pipeline.visible_filled_gap_frames =
            std::max(pipeline.visible_filled_gap_frames, options.missed_frames.filled_gap_frames);
      }
      if (summary.more_visible_frames) ++pipeline.min_visible_frames;
      ApplyVisibilityRule(pipeline, input, summary, sizes, positions, kept);
    }

    ORCHARD_RETURN_IF_ERROR(timer.Begin("refine", 0.6));
    if (options.refinement.enabled && !kept.empty()) {
      std::vector<refinement::FruitTrack> fruits(kept.size());
      for (size_t i = 0; i < kept.size(); ++i) {
        fruits[i].initial_position_map = positions[i];
        for (const fusion::Observation& o : kept[i].observations) {
          fruits[i].observations.push_back({o.frame, o.pixel_centroid, 1.0});
        }
      }
      refinement::RefineOptions ro = options.refinement;
      ro.num_threads = std::max(1, options.pipeline.threads);
      ORCHARD_ASSIGN_OR_RETURN(
          refinement::RefineResult refined,
          refinement::RefineFruitPositions(input.camera, input.views, fruits, ro));
      if (refined.summary.usable) positions = refined.positions_map;
      summary.refinement_report = refined.summary.brief_report;
      summary.refinement_converged = refined.summary.usable;
      summary.refinement_initial_cost = refined.summary.initial_cost;
      summary.refinement_final_cost = refined.summary.final_cost;
    } else {
      summary.refinement_report = "refinement disabled";
    }
    // After refinement: the two sides' tracks of a fruit start from their own LiDAR caps; the
    // refined positions, triangulated from the masks, agree better.
    if (const tracking::SphereMergeOptions merge =
            options.EffectiveSphereMerge(FrameRateHz(input.views));
        merge.max_distance_fraction > 0.0 || merge.max_shared_distance_fraction > 0.0 ||
        merge.one_sphere_reach_fraction > 0.0) {
      ORCHARD_RETURN_IF_ERROR(
          MergeOverlappingFruits(options, merge, input, summary, sizes, positions, kept));
    }

    ORCHARD_RETURN_IF_ERROR(timer.Begin("trees", 0.8));
    ORCHARD_ASSIGN_OR_RETURN(
        TreeStepResult trees,
        AssignFruitTrees(options, input.map_points, input.layout, positions, input.session_start,
                         input.georeference ? &*input.georeference : nullptr,
                         input.georeference_note));
    summary.trunks_detected = trees.trunks_detected;
    summary.tree_source = trees.source;
    for (const std::string& w : trees.warnings) summary.warnings.push_back(w);
    result.trees = std::move(trees.trees);

    for (size_t i = 0; i < kept.size(); ++i) {
      LocalizedFruit f;
      f.position = positions[i];
      f.diameter_m = sizes[i].diameter_m;
      f.diameter_sigma_m = sizes[i].sigma_m;
      f.size_method = sizes[i].method;
      f.size_points = sizes[i].points;
      f.tree = trees.fruit_tree[i];
      for (const fusion::Observation& o : kept[i].observations) {
        f.observations.push_back(Summarize(o));
      }
      if (f.diameter_m) ++summary.fruits_sized;
      if (!f.tree.empty()) ++summary.fruits_with_tree;
      result.fruits.push_back(std::move(f));
    }
    summary.fruits = static_cast<int64_t>(result.fruits.size());
  }
  result.summary = std::move(summary);
  result.georeference = std::move(input.georeference);
  return result;
}

}  // namespace orchard::localize
