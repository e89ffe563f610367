#include "server/api/admin_token.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "server/api/auth.h"

namespace orchard::api {

absl::StatusOr<std::optional<std::string>> EnsureAdminToken(store::Store* store,
                                                            const std::string& data_dir) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t count, store->CountTokens());
  if (count > 0) return std::optional<std::string>();
  std::string secret = GenerateTokenSecret();
  std::string path = absl::StrCat(data_dir, "/admin.token");
  int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) {
    return absl::UnavailableError(absl::StrCat("cannot write ", path, ": ", std::strerror(errno)));
  }
  std::string line = secret + "\n";
  bool ok = write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ok = fsync(fd) == 0 && ok;
  close(fd);
  if (!ok) return absl::UnavailableError(absl::StrCat("cannot write ", path));
  store::TokenRecord t;
  t.name = "admin (first start)";
  t.hash = HashTokenSecret(secret);
  t.role = store::Role::kAdmin;
  ORCHARD_RETURN_IF_ERROR(store->CreateToken(t).status());
  return std::optional<std::string>(secret);
}

}  // namespace orchard::api
