#include "client/cli/job_format.h"

#include <sstream>

#include "client/cli/cli_error.h"
#include "client/cli/output.h"

namespace orchard::cli {

namespace v1 = ::orchard::v1;

std::string JobStateName(v1::JobState state) {
  switch (state) {
    case v1::JOB_STATE_QUEUED:
      return "queued";
    case v1::JOB_STATE_RUNNING:
      return "running";
    case v1::JOB_STATE_SUCCEEDED:
      return "succeeded";
    case v1::JOB_STATE_FAILED:
      return "failed";
    case v1::JOB_STATE_CANCELLED:
      return "cancelled";
    default:
      return "unspecified";
  }
}

std::string JobKindName(v1::JobKind kind) {
  switch (kind) {
    case v1::JOB_KIND_LOCALIZE:
      return "localize";
    case v1::JOB_KIND_ASSOCIATE:
      return "associate";
    default:
      return "unspecified";
  }
}

bool IsTerminal(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

nlohmann::json JobToJson(const v1::Job& job) {
  nlohmann::json j = {
      {"id", job.id()},
      {"kind", JobKindName(job.kind())},
      {"state", JobStateName(job.state())},
      {"orchard", job.orchard()},
      {"session", job.session()},
      {"progress",
       {{"stage", job.progress().stage()},
        {"fraction", job.progress().fraction()},
        {"message", job.progress().message()}}},
      {"attempts", job.attempts()},
      {"cancel_requested", job.cancel_requested()},
      {"create_time", FormatTimestamp(job.create_time())},
      {"start_time", FormatTimestamp(job.start_time())},
      {"end_time", FormatTimestamp(job.end_time())},
  };
  if (job.has_error() && (job.error().code() != 0 || !job.error().message().empty())) {
    j["error"] = {{"code", job.error().code()},
                  {"code_name", StatusCodeName(job.error().code())},
                  {"message", job.error().message()}};
  }
  if (job.has_result()) j["result"] = ProtoToJson(job.result());
  j["parameters"] = job.has_parameters() ? ProtoToJson(job.parameters()) : nlohmann::json::object();
  return j;
}

std::vector<std::string> JobTableHeader() {
  return {"ID", "KIND", "STATE", "STAGE", "PROGRESS", "ORCHARD", "SESSION", "ERROR"};
}

std::vector<std::string> JobTableRow(const v1::Job& job) {
  return {job.id(),
          JobKindName(job.kind()),
          JobStateName(job.state()),
          job.progress().stage(),
          FormatDouble(job.progress().fraction() * 100.0, 0) + "%",
          job.orchard(),
          job.session(),
          job.error().message()};
}

std::string JobDetailText(const v1::Job& job) {
  std::ostringstream out;
  out << "id:         " << job.id() << "\n"
      << "kind:       " << JobKindName(job.kind()) << "\n"
      << "state:      " << JobStateName(job.state())
      << (job.cancel_requested() && !IsTerminal(job.state()) ? " (cancel requested)" : "") << "\n"
      << "orchard:    " << job.orchard() << "\n"
      << "session:    " << job.session() << "\n"
      << "stage:      " << job.progress().stage() << "\n"
      << "progress:   " << FormatDouble(job.progress().fraction() * 100.0, 0) << "%\n";
  if (!job.progress().message().empty()) out << "message:    " << job.progress().message() << "\n";
  if (job.error().code() != 0 || !job.error().message().empty()) {
    out << "error:      " << job.error().message() << " (" << StatusCodeName(job.error().code())
        << ")\n";
  }
  if (job.has_parameters() && job.parameters().fields_size() > 0) {
    out << "parameters: " << ProtoToJson(job.parameters()).dump() << "\n";
  }
  out << "attempts:   " << job.attempts() << "\n"
      << "created:    " << FormatTimestamp(job.create_time()) << "\n"
      << "started:    " << FormatTimestamp(job.start_time()) << "\n"
      << "ended:      " << FormatTimestamp(job.end_time()) << "\n";
  if (job.has_result() && job.result().fields_size() > 0) {
    std::string result = ProtoToJson(job.result()).dump(2);
    for (size_t at = result.find('\n'); at != std::string::npos; at = result.find('\n', at + 1)) {
      result.insert(at + 1, "  ");
    }
    out << "result:\n  " << result << "\n";
  }
  return out.str();
}

std::string JobFailureText(const v1::Job& job) {
  std::string text = "job " + job.id() + " " + JobStateName(job.state());
  if (!job.error().message().empty()) text += ": " + job.error().message();
  return text;
}

}  // namespace orchard::cli
