#include "server/store/blob_store.h"

#include <fcntl.h>
#include <openssl/evp.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace orchard::store {
namespace fs = std::filesystem;
namespace {

absl::Status Errno(absl::string_view what, const std::string& path) {
  int e = errno;
  std::string msg = absl::StrCat(what, " ", path, ": ", std::strerror(e));
  if (e == ENOSPC || e == EDQUOT) return absl::ResourceExhaustedError(msg);
  if (e == ENOENT) return absl::NotFoundError(msg);
  return absl::InternalError(msg);
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

absl::Status SyncDir(const std::string& dir) {
  Fd fd(open(dir.c_str(), O_RDONLY | O_DIRECTORY));
  if (fd.get() < 0) return Errno("open dir", dir);
  if (fsync(fd.get()) != 0) return Errno("fsync dir", dir);
  return absl::OkStatus();
}

std::string Hex(const unsigned char* md, unsigned int len) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < len; ++i) {
    out += kHex[md[i] >> 4];
    out += kHex[md[i] & 15];
  }
  return out;
}

using DigestCtx = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;

DigestCtx NewSha256() {
  DigestCtx ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr);
  return ctx;
}

}  // namespace

// SHA-256 state of each partial upload whose bytes arrived in order.
struct BlobStore::RunningDigests {
  struct Entry {
    DigestCtx ctx = NewSha256();
    int64_t offset = 0;
  };
  std::mutex mu;
  std::map<int64_t, Entry> by_upload;
};

BlobStore::BlobStore(std::string data_dir)
    : dir_(std::move(data_dir)), digests_(std::make_shared<RunningDigests>()) {}

bool IsHexSha256(absl::string_view s) {
  if (s.size() != 64) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

absl::StatusOr<std::string> Sha256OfFile(const std::string& path) {
  Fd fd(open(path.c_str(), O_RDONLY));
  if (fd.get() < 0) return Errno("open", path);
  DigestCtx ctx = NewSha256();
  std::vector<char> buf(1 << 20);
  while (true) {
    ssize_t n = read(fd.get(), buf.data(), buf.size());
    if (n < 0) return Errno("read", path);
    if (n == 0) break;
    EVP_DigestUpdate(ctx.get(), buf.data(), static_cast<size_t>(n));
  }
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_DigestFinal_ex(ctx.get(), md, &len);
  return Hex(md, len);
}

absl::StatusOr<BlobStore> BlobStore::Open(const std::string& data_dir) {
  std::error_code ec;
  for (const char* sub : {"uploads", "bags"}) {
    fs::create_directories(fs::path(data_dir) / sub, ec);
    if (ec) {
      return absl::UnavailableError(
          absl::StrCat("cannot create ", data_dir, "/", sub, ": ", ec.message()));
    }
  }
  return BlobStore(data_dir);
}

std::string BlobStore::PartPath(int64_t upload_id) const {
  return absl::StrCat(dir_, "/uploads/", upload_id, ".part");
}

std::string BlobStore::Absolute(const std::string& relative) const {
  return absl::StrCat(dir_, "/", relative);
}

absl::Status BlobStore::WriteAt(int64_t upload_id, int64_t offset, absl::string_view data) {
  std::string path = PartPath(upload_id);
  Fd fd(open(path.c_str(), O_WRONLY | O_CREAT, 0640));
  if (fd.get() < 0) return Errno("open", path);
  size_t done = 0;
  while (done < data.size()) {
    ssize_t n = pwrite(fd.get(), data.data() + done, data.size() - done,
                       static_cast<off_t>(offset + static_cast<int64_t>(done)));
    if (n < 0) {
      if (errno == EINTR) continue;
      return Errno("write", path);
    }
    done += static_cast<size_t>(n);
  }
  // Drop anything past the new end (a shorter rewrite after a retry).
  if (ftruncate(fd.get(), static_cast<off_t>(offset + static_cast<int64_t>(data.size()))) != 0) {
    return Errno("truncate", path);
  }
  std::lock_guard<std::mutex> lock(digests_->mu);
  if (offset == 0) digests_->by_upload.erase(upload_id);
  auto [it, fresh] = digests_->by_upload.try_emplace(upload_id);
  if (it->second.offset == offset && (offset == 0 || !fresh)) {
    EVP_DigestUpdate(it->second.ctx.get(), data.data(), data.size());
    it->second.offset += static_cast<int64_t>(data.size());
  } else {
    digests_->by_upload.erase(it);  // out of order: PartSha256 re-reads the file
  }
  return absl::OkStatus();
}

int64_t BlobStore::PartSize(int64_t upload_id) const {
  struct stat st;
  if (stat(PartPath(upload_id).c_str(), &st) != 0) return 0;
  return st.st_size;
}

absl::StatusOr<std::string> BlobStore::PartSha256(int64_t upload_id) const {
  {
    std::lock_guard<std::mutex> lock(digests_->mu);
    auto it = digests_->by_upload.find(upload_id);
    if (it != digests_->by_upload.end() && it->second.offset == PartSize(upload_id)) {
      DigestCtx copy(EVP_MD_CTX_new(), EVP_MD_CTX_free);
      EVP_MD_CTX_copy_ex(copy.get(), it->second.ctx.get());
      unsigned char md[EVP_MAX_MD_SIZE];
      unsigned int len = 0;
      EVP_DigestFinal_ex(copy.get(), md, &len);
      return Hex(md, len);
    }
  }
  return Sha256OfFile(PartPath(upload_id));
}

absl::StatusOr<std::string> BlobStore::Promote(int64_t upload_id, const std::string& sha256) {
  if (!IsHexSha256(sha256)) return absl::InvalidArgumentError("sha256 must be 64 hex digits");
  std::string part = PartPath(upload_id);
  {
    Fd fd(open(part.c_str(), O_RDONLY));
    if (fd.get() < 0) return Errno("open", part);
    if (fsync(fd.get()) != 0) return Errno("fsync", part);
  }
  std::string rel_dir = absl::StrCat("bags/", sha256.substr(0, 2));
  std::string rel = absl::StrCat(rel_dir, "/", sha256, ".bag");
  std::error_code ec;
  fs::create_directories(Absolute(rel_dir), ec);
  if (ec) return absl::InternalError(absl::StrCat("mkdir ", rel_dir, ": ", ec.message()));
  if (fs::exists(Absolute(rel), ec)) {
    RemovePart(upload_id);
    return rel;
  }
  if (rename(part.c_str(), Absolute(rel).c_str()) != 0) return Errno("rename", part);
  {
    std::lock_guard<std::mutex> lock(digests_->mu);
    digests_->by_upload.erase(upload_id);
  }
  if (absl::Status s = SyncDir(Absolute(rel_dir)); !s.ok()) return s;
  return rel;
}

void BlobStore::RemovePart(int64_t upload_id) {
  unlink(PartPath(upload_id).c_str());
  std::lock_guard<std::mutex> lock(digests_->mu);
  digests_->by_upload.erase(upload_id);
}

int64_t BlobStore::FreeBytes() const {
  struct statvfs v;
  if (statvfs(dir_.c_str(), &v) != 0) return -1;
  return static_cast<int64_t>(v.f_bavail) * static_cast<int64_t>(v.f_frsize);
}

}  // namespace orchard::store
