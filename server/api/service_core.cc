#include "server/api/service_core.h"

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "common/base/status_macros.h"
#include "server/api/auth.h"
#include "server/api/convert.h"
#include "server/api/ids.h"
#include "server/api/job_parameters.h"
#include "server/api/page_token.h"
#include "server/jobs/job_queue.h"
#include "server/store/blob_store.h"
#include "server/store/store.h"

namespace orchard::api {
namespace {

std::vector<std::string> ScopeOf(const Principal& p) {
  if (p.orchard_scope.empty()) return {};
  return {p.orchard_scope};
}

}  // namespace

ServiceCore::ServiceCore(store::Store* store, store::BlobStore* blobs, jobs::JobQueue* queue,
                         ServiceLimits limits)
    : store_(store), blobs_(blobs), queue_(queue), limits_(limits) {}

bool ServiceCore::Ready() const { return queue_->running(); }

absl::StatusOr<Principal> ServiceCore::Authenticate(absl::string_view bearer_token) const {
  if (bearer_token.empty()) {
    return absl::UnauthenticatedError(
        "missing API token (send 'authorization: Bearer TOKEN'; see DIR/admin.token)");
  }
  ORCHARD_ASSIGN_OR_RETURN(std::optional<store::TokenRecord> t,
                           store_->FindTokenByHash(HashTokenSecret(std::string(bearer_token))));
  if (!t) return absl::UnauthenticatedError("unknown or revoked API token");
  return Principal{FormatId('T', t->id), ToProto(t->role), t->orchard};
}

absl::StatusOr<v1::CreateOrchardResponse> ServiceCore::CreateOrchard(
    const Principal& p, const v1::CreateOrchardRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.name()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_UPLOADER, r.name()));
  absl::StatusOr<store::OrchardRecord> o = store_->CreateOrchard(r.name());
  if (absl::IsAlreadyExists(o.status()) && r.allow_existing()) o = store_->GetOrchard(r.name());
  if (!o.ok()) return o.status();
  v1::CreateOrchardResponse out;
  *out.mutable_orchard() = ToProto(*o);
  return out;
}

absl::StatusOr<v1::GetOrchardResponse> ServiceCore::GetOrchard(const Principal& p,
                                                               const v1::GetOrchardRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.name()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, r.name()));
  ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord o, store_->GetOrchard(r.name()));
  v1::GetOrchardResponse out;
  *out.mutable_orchard() = ToProto(o);
  return out;
}

absl::StatusOr<v1::ListOrchardsResponse> ServiceCore::ListOrchards(
    const Principal& p, const v1::ListOrchardsRequest& r) {
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, p.orchard_scope));
  ORCHARD_ASSIGN_OR_RETURN(
      int size, PageSize(r.page_size(), limits_.default_page_size, limits_.max_page_size));
  ORCHARD_ASSIGN_OR_RETURN(int64_t after, DecodePageToken(r.page_token(), "orchards"));
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::OrchardRecord> rows,
                           store_->ListOrchards({after, size + 1}, ScopeOf(p)));
  v1::ListOrchardsResponse out;
  out.set_next_page_token(FillPage(rows, size, "orchards",
                                   [&](const auto& row) { *out.add_orchards() = ToProto(row); }));
  return out;
}

absl::StatusOr<v1::CreateSessionResponse> ServiceCore::CreateSession(
    const Principal& p, const v1::CreateSessionRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.orchard()));
  ORCHARD_RETURN_IF_ERROR(ValidateDate(r.date()));
  ORCHARD_RETURN_IF_ERROR(ValidateRowName(r.row()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_UPLOADER, r.orchard()));
  if (r.uploads().empty()) {
    return absl::InvalidArgumentError("a session needs at least one finished upload");
  }
  std::string params_json = "{}";
  if (r.has_parameters()) {
    ORCHARD_ASSIGN_OR_RETURN(params_json, JobParametersToJson(r.parameters()));
  }
  ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord orchard, store_->GetOrchard(r.orchard()));
  std::vector<std::pair<int64_t, std::string>> bags;
  for (const std::string& name : r.uploads()) {
    ORCHARD_ASSIGN_OR_RETURN(int64_t id, ParseUploadName(name));
    ORCHARD_ASSIGN_OR_RETURN(store::UploadRecord u, store_->GetUpload(id));
    if (u.orchard_id != orchard.id) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " belongs to orchard '", u.orchard, "', not '", r.orchard(), "'"));
    }
    if (!u.complete || !u.bag_id) {
      return absl::FailedPreconditionError(
          absl::StrCat(name, " is not finished (", u.committed_size, " of ", u.size_bytes,
                       " bytes); a partial upload cannot become a session"));
    }
    bags.emplace_back(*u.bag_id, u.file_name);
  }
  ORCHARD_ASSIGN_OR_RETURN(
      auto created, store_->CreateSessionWithJob(orchard.id, r.date(), r.row(), bags, params_json));
  queue_->Notify();
  v1::CreateSessionResponse out;
  *out.mutable_session() = ToProto(created.first);
  out.set_job(FormatId('J', created.second.id));
  return out;
}

absl::StatusOr<v1::GetSessionResponse> ServiceCore::GetSession(const Principal& p,
                                                               const v1::GetSessionRequest& r) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t id, ParseId('S', r.id(), "session"));
  ORCHARD_ASSIGN_OR_RETURN(store::SessionRecord s, store_->GetSession(id));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, s.orchard));
  v1::GetSessionResponse out;
  *out.mutable_session() = ToProto(s);
  return out;
}

absl::StatusOr<v1::ListSessionsResponse> ServiceCore::ListSessions(
    const Principal& p, const v1::ListSessionsRequest& r) {
  std::optional<int64_t> orchard_id;
  if (!r.orchard().empty()) {
    ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, r.orchard()));
    ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord o, store_->GetOrchard(r.orchard()));
    orchard_id = o.id;
  } else {
    ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, p.orchard_scope));
  }
  ORCHARD_ASSIGN_OR_RETURN(
      int size, PageSize(r.page_size(), limits_.default_page_size, limits_.max_page_size));
  std::string fingerprint = absl::StrCat("sessions:", r.orchard());
  ORCHARD_ASSIGN_OR_RETURN(int64_t after, DecodePageToken(r.page_token(), fingerprint));
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::SessionRecord> rows,
                           store_->ListSessions(orchard_id, ScopeOf(p), {after, size + 1}));
  v1::ListSessionsResponse out;
  out.set_next_page_token(FillPage(rows, size, fingerprint,
                                   [&](const auto& row) { *out.add_sessions() = ToProto(row); }));
  return out;
}

absl::StatusOr<v1::DeleteSessionResponse> ServiceCore::DeleteSession(
    const Principal& p, const v1::DeleteSessionRequest& r) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t id, ParseId('S', r.id(), "session"));
  ORCHARD_ASSIGN_OR_RETURN(store::SessionRecord s, store_->GetSession(id));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_UPLOADER, s.orchard));
  ORCHARD_RETURN_IF_ERROR(store_->DeleteSession(id));
  return v1::DeleteSessionResponse();
}

absl::StatusOr<v1::CreateTokenResponse> ServiceCore::CreateToken(const Principal& p,
                                                                 const v1::CreateTokenRequest& r) {
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_ADMIN, ""));
  if (r.role() == v1::ROLE_UNSPECIFIED || !v1::Role_IsValid(r.role())) {
    return absl::InvalidArgumentError("role is required (ROLE_VIEWER, ROLE_UPLOADER, ROLE_ADMIN)");
  }
  if (!r.orchard().empty()) ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.orchard()));
  if (r.name().size() > 128) return absl::InvalidArgumentError("token name is longer than 128");
  std::string secret = GenerateTokenSecret();
  store::TokenRecord t;
  t.name = r.name().empty() ? "unnamed" : r.name();
  t.hash = HashTokenSecret(secret);
  t.role = FromProto(r.role());
  t.orchard = r.orchard();
  ORCHARD_ASSIGN_OR_RETURN(store::TokenRecord stored, store_->CreateToken(t));
  v1::CreateTokenResponse out;
  *out.mutable_token() = ToProto(stored);
  out.set_secret(secret);
  return out;
}

absl::StatusOr<v1::ListTokensResponse> ServiceCore::ListTokens(const Principal& p,
                                                               const v1::ListTokensRequest&) {
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_ADMIN, ""));
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::TokenRecord> rows, store_->ListTokens());
  v1::ListTokensResponse out;
  for (const store::TokenRecord& t : rows) *out.add_tokens() = ToProto(t);
  return out;
}

absl::StatusOr<v1::DeleteTokenResponse> ServiceCore::DeleteToken(const Principal& p,
                                                                 const v1::DeleteTokenRequest& r) {
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_ADMIN, ""));
  ORCHARD_ASSIGN_OR_RETURN(int64_t id, ParseId('T', r.id(), "token"));
  ORCHARD_RETURN_IF_ERROR(store_->DeleteToken(id));
  return v1::DeleteTokenResponse();
}

}  // namespace orchard::api
