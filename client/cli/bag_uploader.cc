#include "client/cli/bag_uploader.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <thread>
#include <vector>

#include "client/cli/cli_error.h"
#include "client/cli/sha256_file.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

// Transport-level failures: the stream is worth resuming from the committed
// offset. Anything else (bad checksum, permissions, limits) is final.
bool Resumable(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::ABORTED:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::CANCELLED:
    case grpc::StatusCode::UNKNOWN:
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::OUT_OF_RANGE:
      return true;
    default:
      return false;
  }
}

std::chrono::milliseconds Backoff(int attempt) {
  return std::chrono::milliseconds(std::min(250 << std::min(attempt, 5), 8000));
}

std::string BaseName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

}  // namespace

BagUploader::BagUploader(const ClientContext& context, std::string orchard, ProgressBar* progress,
                         UploadOptions options)
    : context_(context),
      orchard_(std::move(orchard)),
      progress_(progress),
      options_(options),
      stub_(v1::UploadService::NewStub(context.channel())) {}

UploadedBag BagUploader::Upload(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw CliError("cannot upload " + path + ": not a readable file", "NOT_FOUND");
  }
  UploadedBag result;
  result.size_bytes = static_cast<int64_t>(std::filesystem::file_size(path, ec));
  if (ec) throw CliError("cannot upload " + path + ": " + ec.message(), "NOT_FOUND");

  const std::string name = BaseName(path);
  progress_->Start("hashing " + name, result.size_bytes);
  auto sha = Sha256File(path, [this](int64_t done) { progress_->Update(done); });
  if (!sha.ok()) throw CliError(std::string(sha.status().message()), "NOT_FOUND");
  result.sha256 = *sha;
  progress_->Finish("hashed " + name + ": sha256 " + result.sha256);

  v1::CreateUploadRequest create;
  create.set_orchard(orchard_);
  create.set_file_name(name);
  create.set_size_bytes(result.size_bytes);
  create.set_sha256(result.sha256);
  v1::CreateUploadResponse created;
  context_.Check(stub_->CreateUpload(context_.Unary().get(), create, &created),
                 "create upload for " + name);
  v1::Upload upload = created.upload();
  result.upload_name = upload.name();
  if (upload.complete()) {
    result.already_stored = true;
    result.bag_id = upload.bag_id();
    progress_->Finish(name + ": already stored on the server (bag " + upload.bag_id() + ")");
    return result;
  }

  int64_t offset = upload.committed_size();
  progress_->Start("uploading " + name, result.size_bytes, offset);
  if (offset > 0) progress_->Note("resuming " + name + " at offset " + std::to_string(offset));
  int attempts = 0;
  while (true) {
    v1::WriteResponse response;
    const grpc::Status status = WriteFrom(path, upload, offset, &response);
    if (status.ok()) {
      if (!response.upload().complete() && response.committed_size() != result.size_bytes) {
        throw CliError("upload of " + name + " ended at " +
                           std::to_string(response.committed_size()) + " of " +
                           std::to_string(result.size_bytes) + " bytes",
                       "DATA_LOSS");
      }
      result.bag_id = response.upload().bag_id();
      result.bytes_sent = result.size_bytes - upload.committed_size();
      break;
    }
    if (!Resumable(status.error_code()) || attempts >= options_.max_resumes) {
      context_.Check(status, "upload " + name);
    }
    ++attempts;
    ++result.resumes;
    std::this_thread::sleep_for(Backoff(attempts));
    const v1::QueryWriteStatusResponse query = QueryStatus(upload.name(), &attempts);
    if (query.complete()) {
      result.bag_id = query.upload().bag_id();
      break;
    }
    offset = query.committed_size();
    progress_->Note("stream broken (" + status.error_message() + "); resuming " + name +
                    " at offset " + std::to_string(offset));
  }
  progress_->Finish();
  return result;
}

grpc::Status BagUploader::WriteFrom(const std::string& path, const v1::Upload& upload,
                                    int64_t offset, v1::WriteResponse* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return grpc::Status(grpc::StatusCode::NOT_FOUND, "cannot reopen " + path);
  in.seekg(offset);
  const int64_t size = upload.size_bytes();
  auto rpc_context = context_.Stream();
  auto writer = stub_->Write(rpc_context.get(), out);
  std::vector<char> buffer(static_cast<size_t>(options_.chunk_bytes));
  v1::WriteRequest request;
  request.set_resource_name(upload.name());
  do {
    const int64_t want = std::min<int64_t>(options_.chunk_bytes, size - offset);
    in.read(buffer.data(), static_cast<std::streamsize>(want));
    if (in.gcount() != want) {
      rpc_context->TryCancel();
      writer->Finish().ok();
      return grpc::Status(
          grpc::StatusCode::DATA_LOSS,
          path + " changed while uploading (short read at " + std::to_string(offset) + ")");
    }
    request.set_write_offset(offset);
    request.set_data(buffer.data(), static_cast<size_t>(want));
    offset += want;
    request.set_finish_write(offset >= size);
    if (!writer->Write(request)) break;  // The server ended the stream: read why.
    progress_->Update(offset);
  } while (offset < size);
  writer->WritesDone();
  return writer->Finish();
}

v1::QueryWriteStatusResponse BagUploader::QueryStatus(const std::string& name, int* attempts) {
  while (true) {
    v1::QueryWriteStatusRequest request;
    request.set_resource_name(name);
    v1::QueryWriteStatusResponse response;
    const grpc::Status status = stub_->QueryWriteStatus(context_.Unary().get(), request, &response);
    if (status.ok()) return response;
    if (!Resumable(status.error_code()) || *attempts >= options_.max_resumes) {
      context_.Check(status, "query upload status of " + name);
    }
    ++*attempts;
    std::this_thread::sleep_for(Backoff(*attempts));
  }
}

}  // namespace orchard::cli
