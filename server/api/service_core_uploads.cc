// Resumable, checksummed uploads of the service core.
#include <mutex>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "server/api/convert.h"
#include "server/api/ids.h"
#include "server/api/service_core.h"
#include "server/store/blob_store.h"
#include "server/store/store.h"
#include "spdlog/spdlog.h"

namespace orchard::api {
namespace {

// Chunks of one upload are applied one at a time.
std::mutex& UploadLock(int64_t id) {
  static std::mutex locks[16];
  return locks[id % 16];
}

// What is really on disk bounds the committed size (chunks are not fsynced
// one by one; a crash may lose the tail, which the client then re-sends).
int64_t Committed(const store::UploadRecord& u, const store::BlobStore& blobs) {
  if (u.complete) return u.size_bytes;
  return std::min(u.committed_size, blobs.PartSize(u.id));
}

}  // namespace

absl::StatusOr<v1::CreateUploadResponse> ServiceCore::CreateUpload(
    const Principal& p, const v1::CreateUploadRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.orchard()));
  ORCHARD_RETURN_IF_ERROR(ValidateFileName(r.file_name()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_UPLOADER, r.orchard()));
  std::string sha = absl::AsciiStrToLower(r.sha256());
  if (!store::IsHexSha256(sha)) {
    return absl::InvalidArgumentError("sha256 must be the 64 hex digits of the file's SHA-256");
  }
  if (r.size_bytes() <= 0) return absl::InvalidArgumentError("size_bytes must be positive");
  if (r.size_bytes() > limits_.max_upload_bytes) {
    return absl::InvalidArgumentError(absl::StrCat("bag of ", r.size_bytes(),
                                                   " bytes exceeds the upload limit of ",
                                                   limits_.max_upload_bytes, " bytes"));
  }
  absl::StatusOr<store::OrchardRecord> orchard = store_->CreateOrchard(r.orchard());
  if (absl::IsAlreadyExists(orchard.status())) orchard = store_->GetOrchard(r.orchard());
  if (!orchard.ok()) return orchard.status();

  store::UploadRecord rec;
  rec.orchard_id = orchard->id;
  rec.file_name = r.file_name();
  rec.size_bytes = r.size_bytes();
  rec.sha256 = sha;
  ORCHARD_ASSIGN_OR_RETURN(std::optional<store::BagRecord> bag, store_->FindBag(sha));
  v1::CreateUploadResponse out;
  if (bag) {
    if (bag->size_bytes != r.size_bytes()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "a stored bag has this SHA-256 but ", bag->size_bytes, " bytes, not ", r.size_bytes()));
    }
    rec.complete = true;
    rec.committed_size = rec.size_bytes;
    rec.bag_id = bag->id;
    ORCHARD_ASSIGN_OR_RETURN(store::UploadRecord u, store_->CreateUpload(rec));
    *out.mutable_upload() = ToProto(u);
    return out;
  }
  ORCHARD_ASSIGN_OR_RETURN(std::optional<store::UploadRecord> open,
                           store_->FindOpenUpload(orchard->id, sha, r.size_bytes()));
  if (open) {
    open->committed_size = Committed(*open, *blobs_);
    *out.mutable_upload() = ToProto(*open);
    return out;
  }
  int64_t free_bytes = blobs_->FreeBytes();
  if (free_bytes >= 0 && free_bytes - r.size_bytes() < limits_.min_free_disk_bytes) {
    return absl::ResourceExhaustedError(
        absl::StrCat("not enough disk space for a bag of ", r.size_bytes(), " bytes: ", free_bytes,
                     " bytes free and ", limits_.min_free_disk_bytes, " must stay free"));
  }
  ORCHARD_ASSIGN_OR_RETURN(store::UploadRecord u, store_->CreateUpload(rec));
  *out.mutable_upload() = ToProto(u);
  return out;
}

absl::StatusOr<v1::WriteResponse> ServiceCore::WriteChunk(const Principal& p,
                                                          const v1::WriteRequest& r) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t id, ParseUploadName(r.resource_name()));
  std::lock_guard<std::mutex> lock(UploadLock(id));
  ORCHARD_ASSIGN_OR_RETURN(store::UploadRecord u, store_->GetUpload(id));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_UPLOADER, u.orchard));
  v1::WriteResponse out;
  if (u.complete) {
    if (r.data().empty() ||
        r.write_offset() + static_cast<int64_t>(r.data().size()) == u.size_bytes) {
      out.set_committed_size(u.size_bytes);
      *out.mutable_upload() = ToProto(u);
      return out;
    }
    return absl::FailedPreconditionError(absl::StrCat(r.resource_name(), " is already complete"));
  }
  if (static_cast<int64_t>(r.data().size()) > limits_.max_chunk_bytes) {
    return absl::InvalidArgumentError(absl::StrCat("chunk of ", r.data().size(),
                                                   " bytes exceeds the limit of ",
                                                   limits_.max_chunk_bytes, " bytes"));
  }
  int64_t committed = Committed(u, *blobs_);
  if (r.write_offset() != committed) {
    return absl::OutOfRangeError(absl::StrCat("write_offset ", r.write_offset(),
                                              " does not match the committed size ", committed,
                                              "; resume from ", committed));
  }
  int64_t end = committed + static_cast<int64_t>(r.data().size());
  if (end > u.size_bytes) {
    return absl::OutOfRangeError(
        absl::StrCat("chunk ends at ", end, ", past the declared size ", u.size_bytes));
  }
  if (!r.data().empty()) {
    ORCHARD_RETURN_IF_ERROR(blobs_->WriteAt(id, committed, r.data()));
    ORCHARD_RETURN_IF_ERROR(store_->SetUploadCommitted(id, end));
  }
  u.committed_size = end;
  if (!r.finish_write()) {
    out.set_committed_size(end);
    *out.mutable_upload() = ToProto(u);
    return out;
  }
  if (end != u.size_bytes) {
    return absl::InvalidArgumentError(absl::StrCat("finish_write at ", end,
                                                   " bytes but the file "
                                                   "was declared as ",
                                                   u.size_bytes, " bytes"));
  }
  ORCHARD_ASSIGN_OR_RETURN(std::string sha, blobs_->PartSha256(id));
  if (sha != u.sha256) {
    blobs_->RemovePart(id);
    store_->SetUploadCommitted(id, 0).IgnoreError();
    spdlog::warn("upload U{} ({}): checksum mismatch, reset", id, u.file_name);
    return absl::InvalidArgumentError(absl::StrCat("SHA-256 of the received bytes (", sha,
                                                   ") does not match the declared ", u.sha256,
                                                   "; the upload was reset, send the file again"));
  }
  ORCHARD_ASSIGN_OR_RETURN(std::string path, blobs_->Promote(id, sha));
  ORCHARD_ASSIGN_OR_RETURN(store::UploadRecord done,
                           store_->CompleteUpload(id, {0, sha, u.size_bytes, path, u.file_name}));
  spdlog::info("upload U{} ({}, {} bytes) complete as bag {}", id, u.file_name, u.size_bytes,
               sha.substr(0, 12));
  out.set_committed_size(done.size_bytes);
  *out.mutable_upload() = ToProto(done);
  return out;
}

absl::StatusOr<v1::QueryWriteStatusResponse> ServiceCore::QueryWriteStatus(
    const Principal& p, const v1::QueryWriteStatusRequest& r) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t id, ParseUploadName(r.resource_name()));
  ORCHARD_ASSIGN_OR_RETURN(store::UploadRecord u, store_->GetUpload(id));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_UPLOADER, u.orchard));
  u.committed_size = Committed(u, *blobs_);
  v1::QueryWriteStatusResponse out;
  out.set_committed_size(u.committed_size);
  out.set_complete(u.complete);
  *out.mutable_upload() = ToProto(u);
  return out;
}

}  // namespace orchard::api
