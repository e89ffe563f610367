#include "server/api/page_token.h"

#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"

namespace orchard::api {

std::string EncodePageToken(absl::string_view fingerprint, int64_t last_id) {
  return absl::WebSafeBase64Escape(absl::StrCat("v1|", fingerprint, "|", last_id));
}

absl::StatusOr<int64_t> DecodePageToken(absl::string_view token, absl::string_view fingerprint) {
  if (token.empty()) return 0;
  std::string raw;
  std::vector<std::string> parts;
  int64_t last = 0;
  if (absl::WebSafeBase64Unescape(token, &raw)) parts = absl::StrSplit(raw, '|');
  if (parts.size() != 3 || parts[0] != "v1" || !absl::SimpleAtoi(parts[2], &last) || last < 0) {
    return absl::InvalidArgumentError("page_token is malformed");
  }
  if (parts[1] != fingerprint) {
    return absl::InvalidArgumentError(
        "page_token was made for a different request (filters must stay the same)");
  }
  return last;
}

absl::StatusOr<int> PageSize(int requested, int default_size, int max_size) {
  if (requested < 0) return absl::InvalidArgumentError("page_size must not be negative");
  if (requested == 0) return default_size;
  return requested > max_size ? max_size : requested;
}

}  // namespace orchard::api
