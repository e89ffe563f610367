// Jobs and queries of the service core.
#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "google/protobuf/util/message_differencer.h"
#include "server/api/convert.h"
#include "server/api/ids.h"
#include "server/api/page_token.h"
#include "server/api/service_core.h"
#include "server/jobs/job_queue.h"
#include "server/store/store.h"

namespace orchard::api {

absl::StatusOr<v1::GetJobResponse> ServiceCore::GetJob(const Principal& p,
                                                       const v1::GetJobRequest& r) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t id, ParseId('J', r.id(), "job"));
  ORCHARD_ASSIGN_OR_RETURN(store::JobRecord j, store_->GetJob(id));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, j.orchard));
  v1::GetJobResponse out;
  *out.mutable_job() = ToProto(j);
  return out;
}

absl::StatusOr<v1::ListJobsResponse> ServiceCore::ListJobs(const Principal& p,
                                                           const v1::ListJobsRequest& r) {
  store::JobFilter f;
  if (!r.orchard().empty()) {
    ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, r.orchard()));
    ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord o, store_->GetOrchard(r.orchard()));
    f.orchard_id = o.id;
  } else {
    ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, p.orchard_scope));
  }
  if (!r.session().empty()) {
    ORCHARD_ASSIGN_OR_RETURN(int64_t sid, ParseId('S', r.session(), "session"));
    f.session_id = sid;
  }
  if (r.state() != v1::JOB_STATE_UNSPECIFIED) {
    if (!v1::JobState_IsValid(r.state())) return absl::InvalidArgumentError("unknown job state");
    f.state = FromProto(r.state());
  }
  if (!p.orchard_scope.empty()) f.orchard_scope = {p.orchard_scope};
  ORCHARD_ASSIGN_OR_RETURN(
      int size, PageSize(r.page_size(), limits_.default_page_size, limits_.max_page_size));
  std::string fingerprint = absl::StrCat("jobs:", r.orchard(), ":", r.session(), ":", r.state());
  ORCHARD_ASSIGN_OR_RETURN(int64_t after, DecodePageToken(r.page_token(), fingerprint));
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::JobRecord> rows,
                           store_->ListJobs(f, {after, size + 1}));
  v1::ListJobsResponse out;
  out.set_next_page_token(
      FillPage(rows, size, fingerprint, [&](const auto& row) { *out.add_jobs() = ToProto(row); }));
  return out;
}

absl::StatusOr<v1::CancelJobResponse> ServiceCore::CancelJob(const Principal& p,
                                                             const v1::CancelJobRequest& r) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t id, ParseId('J', r.id(), "job"));
  ORCHARD_ASSIGN_OR_RETURN(store::JobRecord j, store_->GetJob(id));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_UPLOADER, j.orchard));
  ORCHARD_ASSIGN_OR_RETURN(store::JobRecord after, store_->RequestCancel(id));
  queue_->Notify();
  v1::CancelJobResponse out;
  *out.mutable_job() = ToProto(after);
  return out;
}

absl::StatusOr<v1::Job> ServiceCore::WaitJobChange(const Principal& p, const std::string& id,
                                                   const v1::Job* last,
                                                   std::chrono::steady_clock::time_point deadline) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t job_id, ParseId('J', id, "job"));
  while (true) {
    uint64_t seen = queue_->version();
    ORCHARD_ASSIGN_OR_RETURN(store::JobRecord j, store_->GetJob(job_id));
    ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, j.orchard));
    v1::Job job = ToProto(j);
    if (last == nullptr || !google::protobuf::util::MessageDifferencer::Equals(job, *last) ||
        std::chrono::steady_clock::now() >= deadline) {
      return job;
    }
    // Changes by this process wake us at once; the timeout catches the rest.
    queue_->WaitForChange(seen, std::min(deadline, std::chrono::steady_clock::now() +
                                                       std::chrono::milliseconds(500)));
  }
}

absl::StatusOr<v1::GetCountsResponse> ServiceCore::GetCounts(const Principal& p,
                                                             const v1::GetCountsRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.orchard()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, r.orchard()));
  ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord o, store_->GetOrchard(r.orchard()));
  std::optional<int64_t> session;
  if (!r.session().empty()) {
    ORCHARD_ASSIGN_OR_RETURN(int64_t sid, ParseId('S', r.session(), "session"));
    ORCHARD_ASSIGN_OR_RETURN(store::SessionRecord s, store_->GetSession(sid));
    if (s.orchard_id != o.id) {
      return absl::NotFoundError(
          absl::StrCat("session ", r.session(), " is not in orchard '", r.orchard(), "'"));
    }
    session = sid;
  }
  store::CountGrouping by = store::CountGrouping::kSession;
  if (r.group_by() == v1::COUNT_GROUP_BY_ROW) by = store::CountGrouping::kRow;
  if (r.group_by() == v1::COUNT_GROUP_BY_TREE) by = store::CountGrouping::kTree;
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::CountRecord> rows,
                           store_->CountFruits(o.id, session, by));
  v1::GetCountsResponse out;
  int64_t total = 0;
  for (const store::CountRecord& c : rows) {
    v1::CountRow* row = out.add_rows();
    row->set_session(FormatId('S', c.session_id));
    row->set_date(c.date);
    row->set_row(c.row);
    row->set_tree(c.tree);
    row->set_count(c.count);
    row->set_mean_diameter_m(c.mean_diameter_m);
    row->set_sized(c.sized);
    total += c.count;
  }
  out.set_total(total);
  return out;
}

absl::StatusOr<v1::ListFruitsResponse> ServiceCore::ListFruits(const Principal& p,
                                                               const v1::ListFruitsRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.orchard()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, r.orchard()));
  ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord o, store_->GetOrchard(r.orchard()));
  store::FruitFilter f;
  f.orchard_id = o.id;
  if (!r.session().empty()) {
    ORCHARD_ASSIGN_OR_RETURN(int64_t sid, ParseId('S', r.session(), "session"));
    f.session_id = sid;
  }
  if (!r.tree().empty()) f.tree = r.tree();
  ORCHARD_ASSIGN_OR_RETURN(
      int size, PageSize(r.page_size(), limits_.default_page_size, limits_.max_page_size));
  std::string fingerprint = absl::StrCat("fruits:", r.orchard(), ":", r.session(), ":", r.tree());
  ORCHARD_ASSIGN_OR_RETURN(int64_t after, DecodePageToken(r.page_token(), fingerprint));
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::FruitRecord> rows,
                           store_->ListFruits(f, {after, size + 1}));
  v1::ListFruitsResponse out;
  out.set_next_page_token(FillPage(rows, size, fingerprint,
                                   [&](const auto& row) { *out.add_fruits() = ToProto(row); }));
  ORCHARD_ASSIGN_OR_RETURN(int64_t total, store_->CountFruitsMatching(f));
  out.set_total_size(total);
  return out;
}

absl::StatusOr<v1::ExportResponse> ServiceCore::Export(const Principal& p,
                                                       const v1::ExportRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.orchard()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, r.orchard()));
  ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord o, store_->GetOrchard(r.orchard()));
  v1::ExportResponse out;
  out.set_orchard(o.name);
  constexpr int kPage = 5000;
  int64_t after_session = 0;
  while (true) {
    ORCHARD_ASSIGN_OR_RETURN(std::vector<store::SessionRecord> sessions,
                             store_->ListSessions(o.id, {}, {after_session, kPage}));
    for (const store::SessionRecord& s : sessions) {
      v1::ExportSession* es = out.add_sessions();
      *es->mutable_session() = ToProto(s);
      store::FruitFilter f;
      f.orchard_id = o.id;
      f.session_id = s.id;
      int64_t after = 0;
      while (true) {
        ORCHARD_ASSIGN_OR_RETURN(std::vector<store::FruitRecord> fruits,
                                 store_->ListFruits(f, {after, kPage}));
        for (const store::FruitRecord& fr : fruits) *es->add_fruits() = ToProto(fr);
        if (static_cast<int>(fruits.size()) < kPage) break;
        after = fruits.back().id;
      }
    }
    if (static_cast<int>(sessions.size()) < kPage) break;
    after_session = sessions.back().id;
  }
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::IdentityRecord> ids, store_->ListIdentities(o.id));
  for (const store::IdentityRecord& id : ids) {
    v1::FruitIdentity* fi = out.add_identities();
    fi->set_id(FormatId('I', id.id));
    for (const auto& m : id.members) {
      v1::IdentityMember* mem = fi->add_members();
      mem->set_session(FormatId('S', m.session_id));
      mem->set_fruit(FormatId('F', m.fruit_id));
    }
    for (const auto& l : id.links) {
      v1::IdentityLink* link = fi->add_links();
      link->set_from(FormatId('F', l.from_fruit));
      link->set_to(FormatId('F', l.to_fruit));
      link->set_confidence(l.confidence);
    }
  }
  return out;
}

}  // namespace orchard::api
