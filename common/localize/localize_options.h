#pragma once

// Every parameter of the 3D localization (METHOD.md section B) in one struct, with the defaults
// of METHOD.md; `(ours)` choices are options too. Reported back with each job's result and
// settable per job by dotted key (options_table.h).

#include <string>

#include "absl/status/status.h"
#include "fusion/extrinsic_check.h"
#include "fusion/fuse_frame.h"
#include "fusion/lidar_odometry.h"
#include "fusion/point_window.h"
#include "fusion/pose_corrector.h"
#include "geometry/georeference.h"
#include "refinement/refine_options.h"
#include "segmentation/segmenter.h"
#include "sizing/sizing_options.h"
#include "tracking/count_rule.h"
#include "tracking/fragment_merge.h"
#include "tracking/frame_tracker.h"
#include "tracking/reidentify.h"
#include "tracking/sphere_merge.h"
#include "trees/layout_alignment.h"
#include "trees/tree_assignment.h"
#include "trees/tree_layout.h"
#include "trees/trunk_detection.h"

namespace orchard::localize {

struct TreeOptions {
  trees::TreeAssignOptions assign;
  trees::TrunkOptions trunks;
  trees::LayoutOptions layout;
  trees::AlignOptions align;
  // Whole-tree shifts along the row tried when aligning a layout from another session.
  int max_shift_trees = 4;
  // A lat/lon layout placed by the session's GPS georeference is aligned to the trunks from
  // starts within this distance of the GPS placement (consumer GPS: metre-level errors).
  double gps_search_m = 1.0;
  absl::Status Validate() const;
};

struct PipelineOptions {
  // Worker threads for segmentation (1: segment on the calling thread).
  int threads = 2;
  // Readers of each bag, each keeping one decompressed chunk (the job's bag adapter): a bag
  // written out of time order is decompressed only once with 3 (the simulator's: 2767 chunk
  // loads for 1278 chunks with one reader).
  int bag_readers = 3;
  // Scan points farther than this from the LiDAR are dropped before accumulation (they are
  // beyond any fruit the camera resolves; the projection culls beyond fusion.max_depth_m).
  double max_point_range_m = 8.0;
  // Voxel size of the session map used for trunk detection.
  double map_voxel_m = 0.05;
  // Points of the map farther than this from the LiDAR are not mapped (ground far away).
  double map_max_range_m = 6.0;
  // Every n-th scan goes into the map (trunks need coverage, not every sweep).
  int map_every_n_scans = 4;
  // (ours) Re-identification before the count rule, so a fruit lost and re-tracked counts when
  // its merged track passes the rule; false: the METHOD.md order (count rule, then re-id).
  bool count_after_reid = true;
  // Fruit position: "center" (the sizing step's centre estimate: sphere centre or the point
  // centroid pushed back by the radius) or "centroid" (the paper's centroid of the gated points).
  std::string position = "center";
  // (ours) Visibility rule after sizing: a fruit counts only when at least
  // min_visible_frames of its observations show at least min_visible_fraction of it (mask area
  // over the disc of its estimated diameter at the observation's depth). Fruits only ever seen
  // through gaps in the leaves are not counted, as a person counting the images would not.
  // Fruits without a diameter ("too_sparse") are kept.
  // On (0.3 of the fruit in 4 frames, the simulator's definition of an observable fruit): on the
  // tuning seed row 101 the late sessions went from +3.8 / +11.0 % to +1.2 / +2.2 %. Alone it
  // loses early small fruit on season 11 (mean absolute session error 13.8 -> 16.7 %), which the
  // shorter count rule below wins back (8.8 %).
  double min_visible_fraction = 0.3;
  int min_visible_frames = 4;
  // (ours) A gap of at most this many frames between two well-seen observations counts as
  // well seen (tracking::WellSeenObservations): the detector missed the fruit there. 0: off.
  // With count.filled_gap_frames, tried at 1 and left off: tuning season 11 -3.0 / -2.0 / +3.3 /
  // -1.5 / -0.5 % -> -0.4 / -0.7 / +4.2 / -1.0 / +0.8 %, but row 404 +4.2 / +0.5 / 0.0 / +5.9 %
  // -> +5.3 / +2.9 / +1.5 / +8.1 % (more duplicates than fruit won back). Only in small-fruit
  // sessions: see small_fruit.filled_gap_frames.
  int visible_filled_gap_frames = 0;
  // (ours) The disc of the visibility rule is at least this fraction of the session's median
  // sized diameter: a fruit seen only in part is sized small from its part, which would make
  // its slivers look whole. 0: each fruit's own diameter. On the tuning seed row 101 (08-13) the
  // fruits counted but not observable were sized at 0.44-0.90 of their true diameter. Tuning
  // sessions row 101 08-13 / season 11 07-19 / 08-13: 0 gave +4.8 / -7.5 / -1.6 %, 0.8
  // +1.3 / -7.8 / -2.6 %, 0.9 +0.0 / -9.8 / -3.9 % (it also drops observable fruits that are
  // sized small). Later, 1.1 with min_visible_fraction 0.22 was best of seven pairs on the
  // tuning seeds (sum of absolute session errors 18.6 -> 17.5 points, error events 617 -> 588)
  // but worse held out (23.4 -> 25.6, season 304 July -3.2 / -3.1 -> -4.6 / -4.5 %).
  double visible_diameter_floor = 0.8;
  // (ours) Only the part of the rule's disc inside the image counts (tracking::DiscImage): a
  // fruit entering or leaving the image is cut by its edge, not hidden, and the simulator's
  // observable fruit are measured so. Left off: the tuning seeds' sum of absolute session
  // errors went from 24.0 to 26.9 points (s11f 07-19 -2.5 -> -1.8 %, row 404 +5.9 -> +7.0 %).
  bool visible_disc_in_image = false;
  // (ours) Frames in which the camera turns faster than this (deg/s, from the session's poses) are
  // skipped: at a row's end the walk turns, the pose is least sure and the views are oblique and
  // far. 0: off.
  double max_turn_rate_dps = 0.0;
  // Tracks whose observations all lack LiDAR points have no position: dropped (counted in the
  // summary as "no position").
  absl::Status Validate() const;
};

// sphere_merge.max_shared_distance_fraction: chosen by the segmentation backend.
inline constexpr double kAutoSharedDistance = -1.0;
// sphere_merge.one_sphere_reach_fraction: chosen by the segmentation backend.
inline constexpr double kAutoOneSphereReach = -1.0;
// reid.views_per_side: chosen by the segmentation backend.
inline constexpr int kAutoReidViews = 0;

struct LocalizeOptions {
  segmentation::SegmenterOptions segmentation;
  fusion::PointWindowOptions window;
  // (ours) Scan-to-map registration that removes odometry drift (both sides of a row agree).
  // With an odometry prior of 6 mm / 0.1 mrad per scan: without it the correction walked ~1 m
  // along a 40 m row (tuning seed row 404) and the two passes disagreed (count +37.7 % ->
  // +16.8 %); on row 101 it halved the position median (1.6 -> 0.8 cm). The rotation prior was
  // 0.5 mrad until the return pass of a 40 m row was found turning 2 deg in its last 30 s (the
  // pass registers to its own recent scans more than to the other side's trunk faces): 0.1 mrad
  // (8 x a 1 deg / 100 m heading drift at 0.75 m/s and 10 scans/s) took row 404 from
  // +4.3 to +1.6 % (duplicates 71 -> 18, position median 2.4 -> 2.1 cm). The translation prior
  // was 2 mm until the full-size season (2 rows x 30 trees) showed the correction lagging ~15 s
  // behind the offset that appears when the walk comes round a row end, drawing the row twice:
  // 6 mm on the tuning season 11 took 07-04 from +24.0 to +8.6 % and 08-13 from +7.5 to -5.3 %
  // (batch MAE 43.4 -> 7.3 %); 05-24 -6.8 -> -8.3 %. Short rows move by noise (row 101
  // +1.3 -> +1.2 % over the sessions, row 404 +1.6 -> +1.0 %, season 11 at 10 trees May -10.0 ->
  // -11.2 %, June -6.7 -> -9.6 %, later sessions 0.5-1.1 points better).
  // Trunk and post centres as landmarks (fusion/trunk_landmarks.h) came a round later: the
  // surface map could not tell how far across the row the return pass was, since it shows the
  // other half of each trunk, and the full-size tuning season 11 07-19 drew the rows' starts
  // 9-21 cm off across the row. With the centres: the pose error against the simulated walk
  // (pose_correction_bench --sim) rms 17.4 -> 9.3 cm, the return pass's offset from the first
  // at the row start 20 -> 8 cm, the fruits' median residual there (eval_breakdown.py) at most
  // 3.4 cm, and per-tree batch MAE 30.2 / 15.3 / 4.5 -> 3.4 / 12.1 / 2.8 % (07-04 / 07-19 /
  // 08-13), position median 2.0-2.8 -> 0.8-1.3 cm; row 404 +1.0 -> +1.6 %, batch MAE 2.9 ->
  // 2.4 %.
  // Where the poses come from: "topic" (the bag's odometry topic, e.g. Faster-LIO's /Odometry;
  // a bag without one fails, naming it) or "lidar" (the built-in LiDAR odometry,
  // fusion/lidar_odometry.h, METHOD.md section A; the bag's odometry, if any, is not used).
  std::string odometry_source = "topic";
  fusion::LidarOdometryOptions lidar_odometry;
  fusion::PoseCorrectorOptions pose_correction = [] {
    fusion::PoseCorrectorOptions p;
    p.prior_translation_m = 0.006;
    p.prior_rotation_rad = 0.0001;
    p.trunks.enabled = true;
    return p;
  }();
  fusion::FusionOptions fusion;
  // (ours) A check of the stated LiDAR-camera rotation against the session's masks
  // (fusion/extrinsic_check.h). When it warns, the job localizes the session again with the
  // turn it found (`correct`, and `rig` below), from 15 % of the session on when the check warns
  // there already (`early_fraction`): row 505 with a 0.5 deg error +20.5 / +8.6 / -1.2 / +6.1 %
  // -> +2.3 / +1.5 / -0.6 / +5.5 % (exact extrinsic +2.7 / 0.0 / -2.5 / +4.8 %; measured at 25 %).
  // No exact session of 31 warned (BENCHMARK.md).
  fusion::ExtrinsicCheckOptions extrinsic_check;
  // (ours) The fragment merge's identity check (below) in the frame tracker too: a track and a
  // new mask match only when the track's mean centroid, projected into the new frame, lies within
  // 4 cm (laterally) of the mask's pixel centroid (max_lateral_m). In a cluster the tracker had
  // handed a fruit's track to a neighbour's mask when the detector missed the fruit, and the
  // fruit went on as a second track. Error events (misses + unmatched + counted non-observable):
  // tuning 654 -> 632 (sum of absolute session errors 19.5 -> 18.7 points), held out 395 -> 385
  // (23.4 -> 23.0; row 202, season 303, row 505); 3 / 6 cm on `s11f`: 336 / 340 events against
  // 334 at 4 cm. `--param tracking.max_lateral_m=0` restores the previous tracker.
  tracking::TrackerOptions tracking = [] {
    tracking::TrackerOptions t;
    t.max_lateral_m = 0.04;
    return t;
  }();
  // The count rule: (ours) more than 2 consecutive frames at the simulator's 5 Hz camera, where
  // METHOD.md says more than 3: with the visibility rule (pipeline) removing the fruits seen only
  // in slivers, the count rule need only remove one- and two-frame tracks (false detections),
  // and small fruit seen in few frames is kept (tuning seeds, both with the visibility rule: row
  // 101 mean absolute session error 4.7 -> 3.4 %, season 11 16.7 -> 8.8 %). `--param
  // count.min_consecutive_frames=3` restores METHOD.md's rule. At faster cameras the run scales (10
  // Hz: > 5 frames), so the rule asks for the same time in view (10 Hz tuning seed row 403: > 4
  // frames +11.1 %, > 5 +4.1 %).
  tracking::CountRuleOptions count = [] {
    tracking::CountRuleOptions c;
    c.min_consecutive_frames = 2;
    c.reference_rate_hz = 5.0;
    // (ours) And at the season scenario's 1 m/s walk: a slower walk scales the rule as a faster
    // camera does (CountRuleOptions::reference_speed_mps). The row scenario walks at 0.75 m/s,
    // so its 5 Hz sessions' fruits are seen in a third more frames, the duplicates too: tuning
    // row 404 06-12 / 07-04 / 07-19 / 08-13 +11.3 / +4.3 / +2.5 / +7.6 % -> +5.7 / +2.4 / +1.5 /
    // +8.1 %; held-out row 202 +5.4 / +1.7 / 0.0 / +4.7 % -> -0.7 / +0.4 / -1.5 / +4.7 %; season
    // 11 (0.98-1.00 m/s) unchanged. Both scalings at once asked too much of the 10 Hz camera at
    // 0.75 m/s (tuning row 403 +0.4 -> -9.5 %), so the rule takes the larger.
    c.reference_speed_mps = 1.0;
    // (ours) Where the fragment merge below runs: a track of runs of any length counts when seen
    // in more than 3 frames in all (METHOD.md's number, the simulator's observability rule).
    c.min_total_frames = 3;
    // (ours) Everywhere: a track seen in more than 3 frames in all (scaled: > 7 at 10 Hz) counts
    // when no counted track lies within 6 cm (about a fruit's diameter). At the rig's 10 Hz the
    // fragment merge does not run (fragment_merge.fast_camera_max_session_mask_px), and the
    // fruit that a segmenter loses every few frames was seen in 8-18 frames in runs of 4-5.
    // Tuning row 403 at 10 Hz, four sessions, 07-04 / 07-19 / 08-13 (06-12 unchanged): masks
    // -3.0 / -2.9 / +3.6 % -> +0.9 / +2.0 / +4.2 % (misses 14 / 13 / 4 -> 7 / 6 / 3); built-in
    // -14.3 / -5.9 / +6.8 % -> -10.8 / -1.5 / +10.4 %. 8 cm read the same sums of absolute
    // errors with 133 error events against 129; more than 2 frames read worse. Held out (rows
    // 406, 407, 401 at 10 Hz) the error events fell (masks 153 -> 119, built-in 351 -> 340) but
    // the sums of absolute errors did not (13.7 -> 14.6 and 56.6 -> 56.4). At 5 Hz it counts
    // nothing more: where the fragment merge runs, min_total_frames already counts these.
    // `--param count.isolated_min_total_frames=0` turns it off.
    c.isolated_min_total_frames = 3;
    c.isolated_min_distance_m = 0.06;
    return c;
  }();
  refinement::RefineOptions refinement;
  // Re-identification gates: METHOD.md's (ours) values are 0.10 m and IoU 0.3. With tracks of
  // both sides of a row (front caps ~4/3 r apart) they left a third of the duplicates unmerged
  // on the tuning seed (row 101: count error 19.6 % -> 3.8 % with these); merges still need
  // disjoint frame sets. The distance went from 0.20 to 0.30 m a round later: the rows' second
  // tracks of matched fruit lay 10-30 cm from their first (sum of absolute session errors, tuning
  // row 404 17.7 -> 12.2 points, season 11 10.3 -> 10.2; 0.25 m: 16.3 / 10.5; 0.40 m: 12.8 /
  // 11.2, with real neighbours merged). Views: the default, 0, means three from each side with a
  // per-instance detector (masks from the bag, ONNX) and two with the built-in segmenter. Three
  // instead of two with masks: tuning 22.8 -> 21.7 points (rows 404 and 403, season 11), held
  // out 18.1 -> 17.4 (row 202, season 303, row 401), season 304 4.0 -> 3.3; with the built-in
  // segmenter tuning row 403 read +5.8 -> +7.0 % (its pieces of one fruit merged less).
  tracking::ReidOptions reid = [] {
    tracking::ReidOptions r;
    r.max_distance_m = 0.30;
    r.min_iou = 0.10;
    r.views_per_side = kAutoReidViews;
    return r;
  }();
  // (ours) After sizing, the visibility rule and refinement, tracks with disjoint frames whose
  // spheres overlap (refined centres nearer than half the larger diameter) are one fruit. Before
  // refinement the two sides' tracks of a fruit sit on their own LiDAR caps and few merged
  // (tuning season 11 07-04: 7 merges, +3.3 %; after refinement 20, +0.4 %).
  // Tracks that share frames merge when their centres are nearer than
  // `max_shared_distance_fraction` x the larger diameter and their masks in those frames span
  // at most 1.5 diameters (tracking/sphere_merge.h). The built-in segmenter splits a fruit
  // behind a leaf into pieces tracked side by side (tuning row 101 08-13: 70 duplicates, 69 of
  // them sharing frames); a per-instance detector (masks from the bag, ONNX) does not, and there
  // 0.6 took real neighbours (tuning season 11 08-13 +0.3 -> -1.3 %). So the default, -1, means
  // 0.6 with the built-in backend and 0.4 otherwise. With masks, two counted tracks of one fruit
  // that share a frame or two (often through a neighbour's merged mask), half of them within
  // 4 cm, were most of the duplicates left (tuning `s11f` 07-19: 34 of 53). At 0.4 error events
  // (misses + unmatched + counted non-observable) fell: tuning 632 -> 617 (sum of absolute
  // session errors 18.7 -> 18.6 points; 0.5: 617, 19.5), held out 385 -> 375 (23.0 -> 23.4; row
  // 202, season 303, row 505), season 304 730 -> 727 (9.7 -> 9.9).
  // `--param sphere_merge.max_shared_distance_fraction=0` restores the previous merge with masks.
  // `diameter_floor` (off): each track's diameter in these rules at least that share of the
  // session's median, as pieces are sized from their part. Built-in at 1.0: tuning row 403
  // (10 Hz) +5.8 -> +3.3 %, held-out row 401 +12.9 -> +9.8 %; at 5 Hz the late sessions read
  // lower (held-out row 202 08-13 -2.1 -> -3.7 %, season 303 07-19 -4.9 -> -5.8 %). No effect
  // with masks (row 404, season 11 identical at 0.8).
  // The one-sphere test (`one_sphere_*`, tracking/sphere_merge.h, sizing/one_sphere.h): two
  // counted tracks sharing frames, nearer than one session-median diameter, are one fruit when
  // their points fit one sphere of at most 1.25 x the median diameter, with an RMS of at most
  // 1.2 x the median of the fruits' own fits and half of each track's points on it. The built-in
  // segmenter's pieces pass; neighbours fit worse (tuning rows 403 and 404, season 11: 54 right
  // and 1 wrong of 125 pairs). The default, -1, turns it on for the built-in backend with
  // cameras faster than the count rule's 5 Hz: tuning row 403 (10 Hz) +5.8 -> -0.8 %, 44 -> 34
  // error events. At 5 Hz it also cut error events (row 404 167 -> 149, season 11 448 -> 429)
  // but the sessions there undercount and read lower (sums of absolute errors 30.7 -> 32.3 and
  // 35.4 -> 36.5 points). With masks half its merges were wrong (row 404, season 11).
  tracking::SphereMergeOptions sphere_merge = [] {
    tracking::SphereMergeOptions m;
    m.max_distance_fraction = 0.5;
    m.max_shared_distance_fraction = kAutoSharedDistance;
    m.one_sphere_reach_fraction = kAutoOneSphereReach;
    return m;
  }();
  // (ours) Between re-identification and the count rule, in a session whose median mask is at
  // most 12 px across, short tracks with masks at most 10 px across join the nearest track
  // within 10 cm (tracking/fragment_merge.h); with count.min_total_frames (applied only where
  // the merge runs) the joined frames count. Small fruit seen for two frames from each
  // side of a row, its footprints a few pixels wide and centimetres apart, was dropped piece by
  // piece. Chosen on the tuning seeds with the sphere merge (mean absolute session error over
  // row 101 and season 11: 6.3 -> 3.9 %; season 11 05-24 -18.3 -> -12.4 %). Without the session
  // gate larger fruit overcounted (row 101 07-04 +5.2 %, gated +1.4 %; row 403 at 10 Hz +7.0 %,
  // gated +1.2 %). `--param fragment_merge.max_distance_m=0 --param count.min_total_frames=0
  // --param sphere_merge.max_distance_fraction=0` restores the previous rules. The reach went
  // from 5 to 10 cm a round later: the pieces of a 1.5 cm fruit seen from the two sides scatter
  // that far (tuning season 11: misses + duplicates + false positives 304 -> 260 over the five
  // sessions, 05-24 -12.4 -> -10.0 %, 07-04 +0.4 -> +2.9 %; 7 cm: 05-24 -11.8 %; 15 cm: -7.8 %
  // with 3 more false positives). The session gate (12 px) went with the trunk landmarks: it
  // had kept the merge from joining the displaced duplicates of a bent map, and with the map
  // straight it only cost the sessions of larger fruit their short tracks (tuning, with the
  // landmarks: season 11 full size 07-19 -11.7 -> -3.0 %, 08-13 +0.2 -> +2.5 %; one-session
  // season 11 08-13 -8.5 -> -1.3 %; row 404 +1.6 -> +2.7 %; sum of absolute session errors
  // 24.4 -> 11.9 points). `--param fragment_merge.max_session_mask_px=12` restores the gate.
  // At camera rates above 5 Hz the 12 px gate stays (fast_camera_max_session_mask_px): tuning
  // row 403 at the rig's 10 Hz and 1224 x 1024 read +7.0 % without it, +0.4 % with it.
  // A pair joins only when the better-seen track's centroid, projected into the other's frames,
  // lands within 4 cm (laterally) of its masks (max_lateral_m); with that identity check the
  // reach went from 10 to 20 cm. The merge had joined fragments to a cluster's neighbour by mean
  // centroids. Error events (misses + unmatched + counted non-observable): tuning 695 -> 664
  // (sum of absolute session errors 24.0 -> 24.1 points), held out 439 -> 394 (25.4 -> 25.7),
  // held-out sessions within 2 % 7 -> 10 of 13; duplicated fruit on `s11f` 07-19 60 -> 49.
  // With the check, short tracks of any mask size join (max_mask_px 10 -> 0): larger fruit's
  // short tracks now find their own track, not a neighbour's. Tuning sum 24.1 -> 19.5 points
  // (events 664 -> 654; at 14 px: 20.6, 657), held out 25.7 -> 23.4 (events 394 -> 395).
  // `--param fragment_merge.max_lateral_m=0 --param fragment_merge.max_distance_m=0.10
  // --param fragment_merge.max_mask_px=10` restores the previous merge.
  tracking::FragmentMergeOptions fragment_merge = [] {
    tracking::FragmentMergeOptions f;
    f.max_distance_m = 0.20;
    f.max_lateral_m = 0.04;
    f.max_mask_px = 0.0;
    f.max_session_mask_px = 0.0;
    f.fast_camera_max_session_mask_px = 12.0;
    return f;
  }();
  // (ours) In a session of small fruit (the median apparent diameter of its masks, each mask's
  // equivalent diameter at its depth, at most max_session_diameter_m), a fruit counts with fewer
  // frames: more than min_total_frames in all after the fragment merge (count.min_total_frames
  // otherwise) and min_visible_frames well-seen masks (pipeline.min_visible_frames otherwise).
  // The detector misses 10 % of the masks, so a small fruit in view for 4-6 frames often leaves
  // 3; larger fruit seen for 3 frames is more often a duplicate or a sliver. 0: off. The gate is
  // in metres, not pixels: the tiny scenario's low-resolution camera draws 7 cm fruit at 8.5 px.
  // Tuning season 11 (10 trees per row; medians 1.8 / 2.5 cm in May / June, 4.2-5.7 cm later):
  // 05-24 -10.2 -> -3.4 %, 06-12 -8.5 -> -1.8 %; the same rules in every session overcount
  // later (07-04 / 07-19 / 08-13 +7.6 / +4.3 / +7.6 %, row 404 +8.9 %). The gate is the
  // geometric mean of 2.5 and 4.2 cm. See BENCHMARK.md ("Small-fruit sessions").
  struct SmallFruitOptions {
    double max_session_diameter_m = 0.032;
    int min_total_frames = 2;
    int min_visible_frames = 3;
    // And a gap of at most this many frames between two observations counts as seen, in the
    // count rule and the visibility rule (count.filled_gap_frames and
    // pipeline.visible_filled_gap_frames, the larger of each and this). Tried at 1 and left
    // off: the tuning small-fruit sessions (season 11 05-24 / 06-12, row 404 06-12) went from
    // -3.0 / -2.0 / +4.2 % to -0.4 / -0.7 / +5.3 %, the held-out ones (season 303 05-24 /
    // 06-12, row 202 and row 505 06-12) from -6.2 / +2.3 / -0.7 / +2.7 % to -4.4 / +3.8 / +0.7
    // / +3.5 %: a shift up, not fewer errors.
    int filled_gap_frames = 0;
  } small_fruit;
  // (ours) The rules above were tuned with a detector that misses 10 % of the visible fruit per
  // frame. One that misses more breaks more of a fruit's runs: with the simulator's
  // mask_miss_rate 0.25, tuning row 404 read -2.6 / -3.8 / -3.9 / -2.2 % against +1.5 / +1.4 /
  // +1.0 / +4.3 %. When the session's estimated miss rate (tracking/miss_rate.h: one-frame gaps
  // of the tracks with at least min_observations masks, after re-identification) reaches
  // fill_from_miss_rate, a gap of at most filled_gap_frames frames counts as seen in the count
  // rule and the visibility rule (the larger of each and this): -1.1 / -1.9 / -2.0 / -0.5 %
  // (estimated 21-22 %). At 10 % misses the estimate reads 0.08-0.11 and nothing changes
  // (filling there overcounts: +5.3 / +2.9 / +1.5 / +8.1 %); at 18 % it reads 0.16, where
  // filling already overcounts too (+0.8 / +1.9 / +1.5 / +5.4 % against -0.4 / +0.5 / -1.0 /
  // +2.2 %). 0: off. A session with fewer than min_steps steps (about 40 fruit) is too small to
  // tell: at 10 % misses and 400 steps the estimate's spread is 0.02.
  // The other way, below more_visible_below_miss_rate the visibility rule asks for one more
  // well-seen mask (pipeline.min_visible_frames and small_fruit.min_visible_frames): a better
  // detector lets more slivers and pieces through. Row 404 at mask_miss_rate 0.05 (estimated
  // 5-6 %): +3.4 / +2.9 / +3.9 / +5.9 % -> +3.4 / -1.0 / 0.0 / +1.1 %. 0: off.
  // Both apply only to masks from the bag: the estimate assumes misses that come and go from
  // frame to frame, as the simulated detector's do. The built-in segmenter misses the same fruit
  // frame after frame (it reads 3-6 % at a per-image recall of 0.5-0.75), and an ONNX model's
  // misses were not measured; a detector whose misses persist would read low here.
  struct MissedFramesOptions {
    double fill_from_miss_rate = 0.19;
    double more_visible_below_miss_rate = 0.07;
    int min_observations = 6;
    int filled_gap_frames = 1;
    int min_steps = 400;
  } missed_frames;
  sizing::SizingOptions sizing;
  TreeOptions trees;
  // (ours) The session's map frame on the earth, from its GPS fixes: places lat/lon tree layouts.
  geometry::GeoreferenceOptions georeference;
  PipelineOptions pipeline;
  // A turn of the camera on top of the rig's stated extrinsic (degrees about the camera's x
  // right, y down, z forward axes), and a shift along those axes after the turn (metres): the
  // correction an extrinsic check found (ExtrinsicCheck's best turn and shift), or one set by
  // hand. The camera is then stated body_from_camera * [turn | shift].
  struct RigAdjustment {
    double camera_turn_x_deg = 0.0;
    double camera_turn_y_deg = 0.0;
    double camera_turn_z_deg = 0.0;
    double camera_shift_x_m = 0.0;
    double camera_shift_y_m = 0.0;
    double camera_shift_z_m = 0.0;
    // Added to the calibration's camera time offset (image stamp minus exposure time): each
    // image is placed on the walk at its stamp minus the sum.
    double camera_time_offset_s = 0.0;
  } rig;

  absl::Status Validate() const;
  // `sphere_merge` with the automatic shared-frame gate and one-sphere reach resolved for
  // `segmentation.backend` and the session's camera rate (0: unknown, taken as not fast).
  tracking::SphereMergeOptions EffectiveSphereMerge(double frame_rate_hz = 0.0) const;
  // `reid` with the automatic views per side resolved for `segmentation.backend`.
  tracking::ReidOptions EffectiveReid() const;
};

}  // namespace orchard::localize
