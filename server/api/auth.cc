#include "server/api/auth.h"

#include <openssl/evp.h>
#include <openssl/rand.h>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace orchard::api {

std::string GenerateTokenSecret() {
  unsigned char bytes[24];
  RAND_bytes(bytes, sizeof(bytes));
  return absl::StrCat("orch_", absl::BytesToHexString(absl::string_view(
                                   reinterpret_cast<const char*>(bytes), sizeof(bytes))));
}

std::string HashTokenSecret(const std::string& secret) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(secret.data(), secret.size(), md, &len, EVP_sha256(), nullptr);
  return absl::BytesToHexString(absl::string_view(reinterpret_cast<const char*>(md), len));
}

v1::Role ToProto(store::Role r) { return static_cast<v1::Role>(static_cast<int>(r)); }
store::Role FromProto(v1::Role r) { return static_cast<store::Role>(static_cast<int>(r)); }

absl::Status Authorize(const Principal& p, v1::Role needed, const std::string& orchard) {
  if (p.role < needed) {
    return absl::PermissionDeniedError(absl::StrCat(
        "this needs the ", v1::Role_Name(needed), " role; the token has ", v1::Role_Name(p.role)));
  }
  if (!p.orchard_scope.empty() && orchard != p.orchard_scope) {
    return absl::PermissionDeniedError(
        absl::StrCat("the token is scoped to orchard '", p.orchard_scope, "'",
                     orchard.empty() ? "" : absl::StrCat(", not '", orchard, "'")));
  }
  return absl::OkStatus();
}

}  // namespace orchard::api
