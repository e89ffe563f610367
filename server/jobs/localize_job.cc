#include "server/jobs/localize_job.h"

#include <map>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "common/base/status_macros.h"
#include "localize/localizer.h"
#include "localize/options_table.h"
#include "nlohmann/json.hpp"
#include "server/bag/bag_assessment.h"
#include "server/bag/bag_summary.h"
#include "server/bag/frame_source.h"
#include "server/jobs/async_sink.h"
#include "server/jobs/localize_sink.h"
#include "server/jobs/rig_turn_reuse.h"
#include "spdlog/spdlog.h"

namespace orchard::jobs {
namespace {

struct InspectedBag {
  store::BagRecord record;
  bag::BagSummary summary;
  bag::BagAssessment assessment;
};

nlohmann::json BagJson(const InspectedBag& b) {
  nlohmann::json topics = nlohmann::json::array();
  for (const bag::TopicSummary& t : b.summary.topics) {
    topics.push_back({{"topic", t.name},
                      {"type", t.datatype},
                      {"messages", t.message_count},
                      {"rate_hz", t.rate_hz}});
  }
  return {{"file_name", b.record.file_name},
          {"sha256", b.record.sha256},
          {"size_bytes", b.record.size_bytes},
          {"duration_s", b.summary.duration_s()},
          {"start_time_s", bag::NanosToSeconds(b.summary.start_time_ns)},
          {"end_time_s", bag::NanosToSeconds(b.summary.end_time_ns)},
          {"messages", b.summary.message_count},
          {"lidar_source", b.assessment.lidar_source},
          {"segmentation_source", b.assessment.segmentation_source},
          {"warnings", b.assessment.warnings},
          {"topics", topics}};
}

// Errors name the bag as the user uploaded it, never the server's storage path.
absl::Status ForUser(const absl::Status& s, const std::string& path, const store::BagRecord& b) {
  std::string msg = absl::StrReplaceAll(s.message(), {{path, b.file_name}});
  if (!absl::StrContains(msg, b.file_name)) msg = absl::StrCat(b.file_name, ": ", msg);
  return absl::Status(s.code(), absl::StrCat("bag ", msg));
}

absl::StatusOr<InspectedBag> Inspect(const store::BagRecord& record, store::BlobStore& blobs,
                                     const bag::SensorProfile& profile, bool poses_from_lidar) {
  std::string path = blobs.Absolute(record.path);
  absl::StatusOr<bag::BagSummary> summary = bag::InspectBag(path, profile);
  if (!summary.ok()) return ForUser(summary.status(), path, record);
  bag::BagAssessment assessment = bag::Assess(*summary, profile, poses_from_lidar);
  if (absl::Status s = bag::CheckProcessable(assessment); !s.ok()) {
    return ForUser(s, path, record);
  }
  return InspectedBag{record, std::move(*summary), std::move(assessment)};
}

geometry::Georeference ToGeoreference(const store::SessionGeoreference& r) {
  geometry::Georeference g = geometry::Georeference::FromYawShift(
      {r.origin_lat, r.origin_lon, r.origin_alt_m}, r.yaw_rad, {r.east_m, r.north_m, r.up_m});
  g.rms_m = r.rms_m;
  g.fixes = static_cast<int>(r.fixes);
  g.inliers = static_cast<int>(r.inliers);
  return g;
}

// The orchard's imported layout; in the session's own frame when no earlier session exists.
absl::StatusOr<localize::TreeLayout> LoadLayout(store::Store& st, const store::SessionRecord& s,
                                                std::vector<std::string>* warnings) {
  localize::TreeLayout layout;
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::TreeRecord> trees, st.ListTrees(s.orchard_id));
  int latlon_only = 0;
  for (const store::TreeRecord& t : trees) {
    if (t.source != "imported") continue;
    if (t.lat && t.lon) layout.geodetic_trees.push_back({t.name, t.row, {*t.lat, *t.lon, 0.0}});
    if (!t.x || !t.y) {
      ++latlon_only;
      continue;
    }
    layout.trees.push_back({t.name, t.row, Eigen::Vector3d(*t.x, *t.y, t.z.value_or(0.0))});
  }
  // A layout with map positions for some trees only: those are used, the rest are not.
  if (!layout.trees.empty() && latlon_only > 0) {
    warnings->push_back(absl::StrCat(latlon_only,
                                     " imported trees have only lat/lon and are not used (the "
                                     "rest of the layout has map positions)"));
  }
  if (!layout.trees.empty()) layout.geodetic_trees.clear();  // x/y wins; see below
  store::PageSpec page;
  page.limit = 100000;
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::SessionRecord> sessions,
                           st.ListSessions(s.orchard_id, {}, page));
  auto earlier = [](const store::SessionRecord& a, const store::SessionRecord& b) {
    return a.date < b.date || (a.date == b.date && a.id < b.id);
  };
  const store::SessionRecord* first = nullptr;  // the orchard's first session, when not this one
  for (const store::SessionRecord& other : sessions) {
    if (other.id != s.id && earlier(other, s) && (!first || earlier(other, *first))) {
      first = &other;
    }
  }
  layout.in_session_frame = first == nullptr;
  // An x/y layout in a georeferenced first session's frame also goes on the earth, so this
  // session's GPS can place it whatever the heading of the walk.
  if (first && first->georeference && !layout.trees.empty()) {
    const geometry::Georeference g = ToGeoreference(*first->georeference);
    for (const trees::TreeLayoutEntry& t : layout.trees) {
      layout.geodetic_trees.push_back({t.id, t.row, g.ToGeodetic(t.position)});
    }
  }
  return layout;
}

nlohmann::json SummaryJson(const localize::LocalizeSummary& s) {
  return {{"report", s.BriefReport()},
          {"frames_received", s.frames_received},
          {"frames_processed", s.frames_processed},
          {"frames_skipped", s.frames_skipped},
          {"scans_received", s.scans_received},
          {"scans_used", s.scans_used},
          {"detections", s.detections},
          {"detections_with_points", s.detections_with_points},
          {"tracks", s.tracks},
          {"tracks_merged_by_reid", s.tracks_merged_by_reid},
          {"tracks_dropped_by_count_rule", s.tracks_dropped_by_count_rule},
          {"tracks_dropped_by_visibility", s.tracks_dropped_by_visibility},
          {"median_mask_px", s.median_mask_px},
          {"median_apparent_diameter_m", s.median_apparent_diameter_m},
          {"small_fruit_rules", s.small_fruit_rules},
          {"walk_speed_mps", s.walk_speed_mps},
          {"estimated_miss_rate", s.estimated_miss_rate},
          {"miss_rate_steps", s.miss_rate_steps},
          {"missed_frames_filled", s.missed_frames_filled},
          {"more_visible_frames", s.more_visible_frames},
          {"tracker_pairs_refused_lateral", s.tracker_pairs_refused_lateral},
          {"tracks_merged_by_sphere", s.tracks_merged_by_sphere},
          {"tracks_merged_by_one_sphere", s.tracks_merged_by_one_sphere},
          {"tracks_counted_isolated", s.tracks_counted_isolated},
          {"tracks_merged_by_fragment", s.tracks_merged_by_fragment},
          {"fragment_merges_refused_lateral", s.fragment_merges_refused_lateral},
          {"fruits", s.fruits},
          {"fruits_sized", s.fruits_sized},
          {"fruits_with_tree", s.fruits_with_tree},
          {"trunks_detected", s.trunks_detected},
          {"tree_source", s.tree_source},
          {"gps_fixes", s.gps_fixes},
          {"pose_correction", s.pose_correction},
          {"lidar_odometry", s.lidar_odometry},
          {"extrinsic_check", s.extrinsic_check},
          {"refinement",
           {{"report", s.refinement_report},
            {"usable", s.refinement_converged},
            {"initial_cost", s.refinement_initial_cost},
            {"final_cost", s.refinement_final_cost}}},
          {"warnings", s.warnings}};
}

// The session's map frame on the earth: ENU about `origin`, enu_from_map a yaw and a shift.
nlohmann::json GeoreferenceJson(const localize::LocalizeResult& r) {
  nlohmann::json j = {{"report", r.summary.georeference}};
  if (!r.georeference) return j;
  const geometry::Georeference& g = *r.georeference;
  const geometry::Geodetic& o = g.plane.origin();
  const Eigen::Vector3d t = g.enu_from_map.translation();
  j["origin"] = {{"lat", o.lat_deg}, {"lon", o.lon_deg}, {"alt_m", o.alt_m}};
  j["enu_from_map"] = {{"yaw_rad", g.yaw_rad}, {"translation_m", {t.x(), t.y(), t.z()}}};
  j["fixes"] = g.fixes;
  j["inliers"] = g.inliers;
  j["rms_m"] = g.rms_m;
  j["extent_m"] = g.extent_m;
  return j;
}

nlohmann::json StreamJson(const bag::StreamStats& s) {
  return {{"bags", s.bags},       {"message_bytes", s.message_bytes},
          {"scans", s.scans},     {"points", s.points},
          {"frames", s.frames},   {"frames_with_masks", s.frames_with_labels},
          {"poses", s.poses},     {"imu_samples", s.imu_samples},
          {"skipped", s.skipped}, {"warnings", s.warnings}};
}

CameraMove MoveOf(const localize::LocalizeOptions& o) {
  CameraMove m;
  m << o.rig.camera_turn_x_deg, o.rig.camera_turn_y_deg, o.rig.camera_turn_z_deg,
      o.rig.camera_shift_x_m, o.rig.camera_shift_y_m, o.rig.camera_shift_z_m,
      o.rig.camera_time_offset_s;
  return m;
}

localize::LocalizeOptions WithMove(localize::LocalizeOptions o, const CameraMove& m) {
  o.rig.camera_turn_x_deg = m[0];
  o.rig.camera_turn_y_deg = m[1];
  o.rig.camera_turn_z_deg = m[2];
  o.rig.camera_shift_x_m = m[3];
  o.rig.camera_shift_y_m = m[4];
  o.rig.camera_shift_z_m = m[5];
  o.rig.camera_time_offset_s = m[6];
  return o;
}

// The options with a donor's move (unchanged without one).
localize::LocalizeOptions WithDonorMove(localize::LocalizeOptions o, const RigTurnDonor* donor) {
  return donor ? WithMove(std::move(o), MoveOf(donor->record)) : o;
}

// "(+0.35, +0.35, +0.05) deg about its x, y, z axes[ and shifted by (+1.0, ...) cm along them]"
std::string DescribeMove(const CameraMove& m) {
  std::string s =
      absl::StrFormat("(%+.2f, %+.2f, %+.2f) deg about its x, y, z axes", m[0], m[1], m[2]);
  if (m.segment<3>(3).norm() > 0.0) {
    absl::StrAppend(&s, absl::StrFormat(" and shifted by (%+.1f, %+.1f, %+.1f) cm along them",
                                        100 * m[3], 100 * m[4], 100 * m[5]));
  }
  if (m[6] != 0.0) {
    absl::StrAppend(&s,
                    absl::StrFormat(", its images taken %.1f ms before their stamps", 1000 * m[6]));
  }
  return s;
}

store::LocalizeResult ToStoreResult(const localize::LocalizeResult& r) {
  store::LocalizeResult out;
  for (const localize::LocalizedTree& t : r.trees) {
    if (!t.detected) continue;
    out.detected_trees.push_back({t.id, t.row, t.position.x(), t.position.y(), t.position.z()});
  }
  for (const localize::LocalizedFruit& f : r.fruits) {
    store::FruitRecord rec;
    rec.x = f.position.x();
    rec.y = f.position.y();
    rec.z = f.position.z();
    rec.diameter_m = f.diameter_m;
    rec.diameter_sigma_m = f.diameter_sigma_m;
    rec.size_method = f.size_method;
    rec.size_points = f.size_points;
    rec.tree = f.tree;
    rec.observation_count = static_cast<int32_t>(f.observations.size());
    for (const localize::FruitObservationSummary& o : f.observations) {
      rec.observations.push_back(
          {o.frame, o.stamp_s, o.box_x0, o.box_y0, o.box_x1, o.box_y1, o.u, o.v});
    }
    out.fruits.push_back(std::move(rec));
  }
  return out;
}

}  // namespace

absl::StatusOr<localize::LocalizeOptions> JobOptions(const store::JobRecord& job,
                                                     bool masks_available) {
  localize::LocalizeOptions options;
  nlohmann::json params = nlohmann::json::object();
  if (!job.params_json.empty()) {
    params = nlohmann::json::parse(job.params_json, nullptr, false);
    if (params.is_discarded()) return absl::InvalidArgumentError("job parameters are not JSON");
  }
  // Default backend: the masks the bag carries, else the built-in segmenter.
  options.segmentation.backend = masks_available ? "masks" : "builtin";
  ORCHARD_RETURN_IF_ERROR(localize::ApplyOptionsJson(params, &options));
  if (options.segmentation.backend == "masks" && !masks_available) {
    return absl::FailedPreconditionError(
        "segmentation.backend is \"masks\" but the bags have no mask topic");
  }
  return options;
}

absl::Status RunLocalizeJob(JobContext& ctx, const LocalizeJobConfig& config) {
  const bag::SensorProfile& profile = config.profile;
  if (!ctx.job().session_id) return absl::InvalidArgumentError("localize job without a session");
  int64_t session_id = *ctx.job().session_id;
  ORCHARD_RETURN_IF_ERROR(ctx.BeginStage("load", 0.01, "reading the session"));
  ORCHARD_ASSIGN_OR_RETURN(store::SessionRecord session, ctx.store()->GetSession(session_id));
  if (session.bags.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("session S", session_id, " has no bags"));
  }

  ORCHARD_RETURN_IF_ERROR(ctx.BeginStage("inspect", 0.02, "reading bag indexes"));
  // Whether the bags need an odometry topic (bad parameters are reported below, with the rest).
  const absl::StatusOr<localize::LocalizeOptions> early = JobOptions(ctx.job(), true);
  const bool poses_from_lidar = early.ok() && early->odometry_source == "lidar";
  std::vector<InspectedBag> bags;
  std::vector<std::string> paths;
  bool masks_available = false;
  double duration = 0;
  for (size_t i = 0; i < session.bags.size(); ++i) {
    ORCHARD_ASSIGN_OR_RETURN(InspectedBag b,
                             Inspect(session.bags[i], *ctx.blobs(), profile, poses_from_lidar));
    for (const bag::TopicSummary& t : b.summary.topics) {
      if (t.name == profile.masks_topic && t.message_count > 0) masks_available = true;
    }
    duration += b.summary.duration_s();
    paths.push_back(ctx.blobs()->Absolute(b.record.path));
    bags.push_back(std::move(b));
  }
  ORCHARD_ASSIGN_OR_RETURN(localize::LocalizeOptions options,
                           JobOptions(ctx.job(), masks_available));
  std::vector<std::string> warnings;
  ORCHARD_ASSIGN_OR_RETURN(localize::TreeLayout layout,
                           LoadLayout(*ctx.store(), session, &warnings));

  // The orchard's confirmed camera turns, when this job may start from one of them.
  std::vector<RigTurnDonor> donors;
  if (options.extrinsic_check.correct && options.extrinsic_check.reuse &&
      MoveOf(options).norm() == 0.0) {
    absl::StatusOr<std::vector<RigTurnDonor>> found =
        FindRigTurnDonors(*ctx.store(), ctx.job().orchard_id, ctx.job().id);
    if (found.ok()) {
      donors = std::move(*found);
    } else {
      spdlog::warn("job J{} session S{}: the orchard's camera turns were not read: {}",
                   ctx.job().id, session_id, found.status().ToString());
    }
  }

  // One pass over the session's bags: stream, then the localizer's finishing stages. A second
  // pass (the extrinsic check's correction) prefixes its stages with "corrected.". Progress
  // runs from `lo` to 0.95.
  struct Pass {
    // Set when the pass stopped early because the extrinsic check warned.
    std::optional<fusion::ExtrinsicCheckResult> early_check;
    double early_at = 0.0;  // the share of the session streamed then
    // Set when the pass stopped at its first frame: the donor whose stated extrinsic is this
    // session's calls for another turn than the pass started with (null: none matches).
    bool restart = false;
    const RigTurnDonor* rematched = nullptr;
    double reached = 0.0;  // the progress reported last
    localize::LocalizeResult located;
    bag::StreamStats stats;
    std::vector<std::string> sink_warnings;
    std::string rig_source;
    std::optional<geometry::Pose> stated_body_from_camera;
    // The stream's sub-stages of a pass that stopped at the early check.
    std::map<std::string, double> early_stream_stages;
  };
  const double start = bags.front().summary.start_time_ns * 1e-9;
  auto run_pass = [&](const localize::LocalizeOptions& pass_options, localize::TreeLayout layout,
                      const std::string& prefix, double lo,
                      const std::vector<RigTurnDonor>* match) -> absl::StatusOr<Pass> {
    constexpr double kStreamShare = 0.83;  // of the pass's progress; the finishing stages the rest
    ORCHARD_RETURN_IF_ERROR(
        ctx.BeginStage(prefix + "stream", lo, "decoding, segmenting, fusing, tracking"));
    ORCHARD_ASSIGN_OR_RETURN(std::unique_ptr<localize::SessionLocalizer> localizer,
                             localize::SessionLocalizer::Create(pass_options, std::move(layout)));
    int64_t frames = 0;
    Pass pass;
    pass.reached = lo;
    const double early =
        pass_options.extrinsic_check.correct ? pass_options.extrinsic_check.early_fraction : 0.0;
    bool early_checked = early <= 0.0;
    LocalizeSink* sink_ptr = nullptr;
    auto on_frame = [&](double stamp) -> absl::Status {
      ++frames;
      if (match && frames == 1 && sink_ptr->stated_body_from_camera()) {
        const RigTurnDonor* m = MatchingDonor(*match, *sink_ptr->stated_body_from_camera());
        const CameraMove want = m ? MoveOf(m->record) : CameraMove::Zero();
        if ((want - MoveOf(pass_options)).norm() > 1e-12) {
          pass.restart = true;
          pass.rematched = m;
          return absl::AbortedError("another camera turn applies: starting again");
        }
      }
      if (frames % 25 != 0) return absl::OkStatus();
      ORCHARD_RETURN_IF_ERROR(ctx.CheckPoint());
      const double done = duration > 0 ? std::clamp((stamp - start) / duration, 0.0, 1.0) : 0.0;
      // With too few masks yet to judge, again at the next checkpoint.
      if (!early_checked && done >= early && localizer->ExtrinsicCheckCanJudge()) {
        early_checked = true;
        std::optional<fusion::ExtrinsicCheckResult> r = localizer->CheckExtrinsicNow();
        if (r && r->inconsistent) {
          pass.early_check = std::move(r);
          pass.early_at = done;
          return absl::AbortedError("the extrinsic check warned: starting again corrected");
        }
      }
      pass.reached = lo + (0.95 - lo) * kStreamShare * done;
      ctx.Progress(pass.reached, absl::StrFormat("%s%d frames, %.0f of %.0f s", prefix, frames,
                                                 stamp - start, duration));
      return absl::OkStatus();
    };
    LocalizeSink sink(localizer.get(), config.calibration, on_frame);
    sink_ptr = &sink;
    // 10 s of a 10 Hz LiDAR: where the camera stops, cancellation, shutdown and the time limit
    // still apply during the stream.
    constexpr int64_t kScansPerCheckpoint = 100;
    int64_t scans = 0;
    sink.set_on_scan([&](double) -> absl::Status {
      return ++scans % kScansPerCheckpoint == 0 ? ctx.CheckPoint() : absl::OkStatus();
    });
    bag::StreamOptions stream_options;
    stream_options.require_masks = pass_options.segmentation.backend == "masks";
    stream_options.poses_from_lidar = pass_options.odometry_source == "lidar";
    stream_options.bag_readers = pass_options.pipeline.bag_readers;
    stream_options.camera_time_offset_s =
        (config.calibration ? config.calibration->camera_time_offset_s : 0.0) +
        pass_options.rig.camera_time_offset_s;
    // Decoding on this thread, the pipeline on the sink's: the two overlap.
    AsyncSink async(&sink, 32);
    absl::Status streamed = bag::StreamSession(paths, profile, stream_options, async, &pass.stats);
    absl::Status consumed = async.Close();
    if (streamed.ok()) streamed = consumed;
    if (streamed.ok()) streamed = sink.Flush();
    if (pass.early_check) pass.early_stream_stages = localizer->StreamStageSeconds();
    if (pass.early_check || pass.restart) return pass;
    if (!streamed.ok()) {
      std::string msg(streamed.message());
      for (size_t i = 0; i < bags.size(); ++i) {
        msg = absl::StrReplaceAll(msg, {{paths[i], bags[i].record.file_name}});
      }
      return absl::Status(streamed.code(), msg);
    }
    auto on_stage = [&](const std::string& stage, double fraction) {
      pass.reached = lo + (0.95 - lo) * (kStreamShare + (1.0 - kStreamShare) * fraction);
      return ctx.BeginStage(prefix + stage, pass.reached, prefix + stage);
    };
    ORCHARD_ASSIGN_OR_RETURN(pass.located, localizer->Finish(on_stage));
    pass.sink_warnings = sink.warnings();
    pass.rig_source = sink.rig_source();
    pass.stated_body_from_camera = sink.stated_body_from_camera();
    return pass;
  };

  // The first pass starts from the latest confirmed turn; at its first frame it starts again
  // with the latest one whose stated extrinsic is this session's, if that is another turn.
  const bool user_turn = MoveOf(options).norm() > 0.0;
  const RigTurnDonor* borrowed = nullptr;
  if (!donors.empty() && MoveOf(donors.front().record).norm() > 0.0) borrowed = &donors.front();
  ORCHARD_ASSIGN_OR_RETURN(Pass pass, run_pass(WithDonorMove(options, borrowed), layout, "", 0.05,
                                               donors.empty() ? nullptr : &donors));
  if (pass.restart) {
    if (borrowed) {
      warnings.push_back(absl::StrFormat(
          "the camera turn of job J%d (session S%d) was not reused: that session's stated "
          "LiDAR-camera extrinsic is not this one's",
          borrowed->job_id, borrowed->session_id));
    }
    borrowed =
        pass.rematched && MoveOf(pass.rematched->record).norm() > 0.0 ? pass.rematched : nullptr;
    ORCHARD_ASSIGN_OR_RETURN(pass,
                             run_pass(WithDonorMove(options, borrowed), layout, "", 0.05, nullptr));
  }
  options = WithDonorMove(options, borrowed);
  const std::string borrowed_from =
      borrowed ? absl::StrFormat("job J%d (session S%d)", borrowed->job_id, borrowed->session_id)
               : "";
  const std::optional<fusion::ExtrinsicCheckResult> check =
      pass.early_check ? pass.early_check : pass.located.extrinsic_check;
  bool corrected_here = false;
  std::optional<localize::LocalizeSummary> first_summary;  // a first pass that ran to its end
  std::map<std::string, double> first_early_stages;        // or one that stopped early
  if (options.extrinsic_check.correct && check && check->inconsistent) {
    CameraMove found;
    found << check->best_turn_deg, check->best_shift_m, check->best_time_offset_s;
    localize::LocalizeOptions corrected = WithMove(options, MoveOf(options) + found);
    corrected.extrinsic_check.correct = false;
    spdlog::info("job J{} session S{}: localizing again with the camera turned by {} more",
                 ctx.job().id, session_id, DescribeMove(found));
    const std::string first_report =
        pass.early_check ? absl::StrFormat("after %.0f %% of the session, %s",
                                           100.0 * pass.early_at, check->BriefReport())
                         : pass.located.summary.extrinsic_check;
    const double lo = std::min(pass.reached, 0.5);
    if (!pass.early_check) first_summary = pass.located.summary;
    first_early_stages = pass.early_stream_stages;
    ORCHARD_ASSIGN_OR_RETURN(pass, run_pass(corrected, layout, "corrected.", lo, nullptr));
    warnings.push_back(absl::StrFormat(
        "the session was localized again with the camera turned by %s (extrinsic_check.correct; "
        "parameters rig.camera_turn_*_deg, rig.camera_shift_*_m, rig.camera_time_offset_s)%s; the "
        "first pass's check: %s",
        DescribeMove(MoveOf(corrected)),
        borrowed ? absl::StrCat(", starting from the turn of ", borrowed_from) : "", first_report));
    options = corrected;
    corrected_here = true;
  } else if (borrowed) {
    warnings.push_back(absl::StrFormat(
        "the camera was turned by %s from the start: the orchard's latest turn for this stated "
        "LiDAR-camera extrinsic, which the check of %s confirmed (extrinsic_check.reuse; the "
        "rig's calibration should be corrected); this session's check: %s",
        DescribeMove(MoveOf(options)), borrowed_from, pass.located.summary.extrinsic_check));
  }
  RigTurnRecord rig_turn;
  if (pass.stated_body_from_camera)
    rig_turn.stated_body_from_camera = *pass.stated_body_from_camera;
  rig_turn.turn_deg = MoveOf(options).head<3>();
  rig_turn.shift_m = MoveOf(options).segment<3>(3);
  rig_turn.time_offset_s = MoveOf(options)[6];
  rig_turn.turn_from = corrected_here ? "extrinsic check"
                       : borrowed     ? absl::StrCat("job J", borrowed->job_id)
                       : user_turn    ? "parameters"
                                      : "none";
  rig_turn.check = CheckVerdict(pass.located.extrinsic_check);
  localize::LocalizeResult& located = pass.located;
  const bag::StreamStats& stats = pass.stats;

  ORCHARD_RETURN_IF_ERROR(ctx.BeginStage("store", 0.95, "storing the result"));
  store::LocalizeResult result = ToStoreResult(located);
  result.job_id = ctx.job().id;
  result.session_id = session_id;
  nlohmann::json bags_json = nlohmann::json::array();
  for (const InspectedBag& b : bags) {
    for (const bag::TopicSummary& t : b.summary.topics) {
      result.topics.push_back(store::BagTopicRecord{
          b.record.id, t.name, t.datatype, static_cast<int64_t>(t.message_count),
          bag::NanosToSeconds(t.first_time_ns), bag::NanosToSeconds(t.last_time_ns)});
    }
    bags_json.push_back(BagJson(b));
  }
  result.stage_seconds = ctx.FinishStages();
  // The stream's sub-stages of each pass that finished, named as its stream stage is.
  auto add_substages = [&](const localize::LocalizeSummary& s, const std::string& prefix) {
    for (const auto& [stage, seconds] : s.stage_seconds) {
      if (stage.rfind("stream.", 0) == 0)
        result.stage_seconds.emplace_back(prefix + stage, seconds);
    }
  };
  if (first_summary) add_substages(*first_summary, "");
  for (const auto& [stage, seconds] : first_early_stages) {
    result.stage_seconds.emplace_back(stage, seconds);
  }
  add_substages(located.summary, corrected_here ? "corrected." : "");
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, seconds] : result.stage_seconds) stages[stage] = seconds;
  for (const std::string& w : pass.sink_warnings) warnings.push_back(w);
  nlohmann::json summary = {{"bags", bags_json},
                            {"duration_s", duration},
                            {"fruit_count", result.fruits.size()},
                            {"tree_count", located.trees.size()},
                            {"pipeline", "localize"},
                            {"segmentation", options.segmentation.backend},
                            {"rig", pass.rig_source},
                            {"rig_extrinsic", RigTurnJson(rig_turn)},
                            {"localization", SummaryJson(located.summary)},
                            {"georeference", GeoreferenceJson(located)},
                            {"stream", StreamJson(stats)},
                            {"warnings", warnings}};
  result.session_summary_json = summary.dump();
  summary["stage_seconds"] = stages;
  summary["parameters"] = localize::OptionsToJson(options);
  result.job_result_json = summary.dump();
  spdlog::info("job J{} session S{}: {}", ctx.job().id, session_id, located.summary.BriefReport());
  return ctx.store()->StoreLocalizeResult(result);
}

}  // namespace orchard::jobs
