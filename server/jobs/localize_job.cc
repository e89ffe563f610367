#include "server/jobs/localize_job.h"

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "common/base/status_macros.h"
#include "nlohmann/json.hpp"
#include "server/bag/bag_assessment.h"
#include "server/bag/bag_summary.h"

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
                                     const bag::SensorProfile& profile) {
  std::string path = blobs.Absolute(record.path);
  absl::StatusOr<bag::BagSummary> summary = bag::InspectBag(path, profile);
  if (!summary.ok()) return ForUser(summary.status(), path, record);
  bag::BagAssessment assessment = bag::Assess(*summary, profile);
  if (absl::Status s = bag::CheckProcessable(assessment); !s.ok()) {
    return ForUser(s, path, record);
  }
  return InspectedBag{record, std::move(*summary), std::move(assessment)};
}

}  // namespace

absl::Status RunLocalizeJob(JobContext& ctx, const bag::SensorProfile& profile) {
  if (!ctx.job().session_id) return absl::InvalidArgumentError("localize job without a session");
  int64_t session_id = *ctx.job().session_id;
  ORCHARD_RETURN_IF_ERROR(ctx.BeginStage("load", 0.02, "reading the session"));
  ORCHARD_ASSIGN_OR_RETURN(store::SessionRecord session, ctx.store()->GetSession(session_id));
  if (session.bags.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("session S", session_id, " has no bags"));
  }

  ORCHARD_RETURN_IF_ERROR(ctx.BeginStage("inspect", 0.05, "reading bag indexes"));
  std::vector<InspectedBag> bags;
  for (size_t i = 0; i < session.bags.size(); ++i) {
    ORCHARD_ASSIGN_OR_RETURN(InspectedBag b, Inspect(session.bags[i], *ctx.blobs(), profile));
    bags.push_back(std::move(b));
    ctx.Progress(0.05 + 0.85 * static_cast<double>(i + 1) / session.bags.size(),
                 absl::StrCat("inspected ", i + 1, " of ", session.bags.size(), " bags"));
  }

  ORCHARD_RETURN_IF_ERROR(ctx.BeginStage("store", 0.95, "storing the result"));
  store::LocalizeResult result;
  result.job_id = ctx.job().id;
  result.session_id = session_id;
  nlohmann::json bags_json = nlohmann::json::array();
  double duration = 0;
  for (const InspectedBag& b : bags) {
    for (const bag::TopicSummary& t : b.summary.topics) {
      result.topics.push_back(store::BagTopicRecord{
          b.record.id, t.name, t.datatype, static_cast<int64_t>(t.message_count),
          bag::NanosToSeconds(t.first_time_ns), bag::NanosToSeconds(t.last_time_ns)});
    }
    duration += b.summary.duration_s();
    bags_json.push_back(BagJson(b));
  }
  result.stage_seconds = ctx.FinishStages();
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, seconds] : result.stage_seconds) stages[stage] = seconds;
  nlohmann::json summary = {{"bags", bags_json},
                            {"duration_s", duration},
                            {"fruit_count", result.fruits.size()},
                            {"pipeline", "inspect"}};
  result.session_summary_json = summary.dump();
  summary["stage_seconds"] = stages;
  result.job_result_json = summary.dump();
  return ctx.store()->StoreLocalizeResult(result);
}

}  // namespace orchard::jobs
