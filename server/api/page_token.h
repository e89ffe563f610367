#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace orchard::api {

// AIP-158 page tokens: opaque to clients, bound to the request that made them
// (a fingerprint of its filters), carrying the last id returned.
std::string EncodePageToken(absl::string_view fingerprint, int64_t last_id);
// The id to continue after (0 for an empty token); InvalidArgument for a token
// that is malformed or was made for a different request.
absl::StatusOr<int64_t> DecodePageToken(absl::string_view token, absl::string_view fingerprint);

// page_size 0 means `default_size`; negative is InvalidArgument; larger than
// `max_size` is clamped.
absl::StatusOr<int> PageSize(int requested, int default_size, int max_size);

// Fills a page from `rows` (fetched with one row more than `size`, so a next
// page is known to exist): `add` for the first `size` rows; the token of the
// next page when there is one, else "".
template <typename Row, typename Add>
std::string FillPage(const std::vector<Row>& rows, int size, absl::string_view fingerprint,
                     Add add) {
  for (int i = 0; i < static_cast<int>(rows.size()) && i < size; ++i) add(rows[i]);
  if (static_cast<int>(rows.size()) <= size) return "";
  return EncodePageToken(fingerprint, rows[size - 1].id);
}

}  // namespace orchard::api
