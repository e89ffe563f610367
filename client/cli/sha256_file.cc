#include "client/cli/sha256_file.h"

#include <openssl/evp.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

#include "absl/status/status.h"

namespace orchard::cli {
namespace {

constexpr size_t kBlockBytes = size_t{1} << 20;

struct DigestContextDeleter {
  void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
};
using DigestContext = std::unique_ptr<EVP_MD_CTX, DigestContextDeleter>;

std::string Hex(const unsigned char* digest, unsigned int length) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(length * 2);
  for (unsigned int i = 0; i < length; ++i) {
    hex.push_back(kDigits[digest[i] >> 4]);
    hex.push_back(kDigits[digest[i] & 0xf]);
  }
  return hex;
}

class Hasher {
 public:
  Hasher() : context_(EVP_MD_CTX_new()) {
    ok_ = context_ != nullptr && EVP_DigestInit_ex(context_.get(), EVP_sha256(), nullptr) == 1;
  }
  bool Update(const void* data, size_t size) {
    ok_ = ok_ && EVP_DigestUpdate(context_.get(), data, size) == 1;
    return ok_;
  }
  absl::StatusOr<std::string> Finish() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    if (!ok_ || EVP_DigestFinal_ex(context_.get(), digest, &length) != 1) {
      return absl::InternalError("OpenSSL SHA-256 failed");
    }
    return Hex(digest, length);
  }

 private:
  DigestContext context_;
  bool ok_ = false;
};

}  // namespace

absl::StatusOr<std::string> Sha256File(const std::string& path, const HashProgress& progress) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError("cannot open " + path + ": " + std::strerror(errno));
  }
  Hasher hasher;
  std::vector<char> block(kBlockBytes);
  int64_t done = 0;
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const std::streamsize got = in.gcount();
    if (got <= 0) break;
    if (!hasher.Update(block.data(), static_cast<size_t>(got))) break;
    done += got;
    if (progress) progress(done);
  }
  if (in.bad()) return absl::DataLossError("read error on " + path);
  return hasher.Finish();
}

std::string Sha256Hex(const std::string& bytes) {
  Hasher hasher;
  hasher.Update(bytes.data(), bytes.size());
  auto hex = hasher.Finish();
  return hex.ok() ? *hex : std::string();
}

}  // namespace orchard::cli
