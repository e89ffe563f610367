// Tree layouts of the service core.
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "server/api/convert.h"
#include "server/api/ids.h"
#include "server/api/page_token.h"
#include "server/api/service_core.h"
#include "server/store/store.h"

namespace orchard::api {
namespace {

constexpr int kMaxTreesPerImport = 100000;

bool Finite(double v) { return std::isfinite(v); }

// The store record of one requested tree; INVALID_ARGUMENT naming the tree.
absl::StatusOr<store::TreeRecord> ToRecord(const v1::Tree& t, int index) {
  const std::string where = t.id().empty() ? absl::StrCat("trees[", index, "]")
                                           : absl::StrCat("trees[", index, "] (", t.id(), ")");
  auto bad = [&](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": ", why));
  };
  if (absl::Status s = ValidateTreeId(t.id()); !s.ok()) return bad(s.message());
  if (absl::Status s = ValidateRowName(t.row()); !s.ok()) return bad(s.message());
  store::TreeRecord out;
  out.name = t.id();
  out.row = t.row();
  const int n = t.position_size();
  if (n != 0 && n != 2 && n != 3) {
    return bad(absl::StrCat("position needs 2 or 3 numbers ([x, y] or [x, y, z]), got ", n));
  }
  for (double v : t.position()) {
    if (!Finite(v)) return bad("position holds a number that is not finite");
  }
  if (n >= 2) {
    out.x = t.position(0);
    out.y = t.position(1);
  }
  if (n == 3) out.z = t.position(2);
  // lat/lon count when has_latlon is set, or when either is non-zero (JSON
  // callers may leave has_latlon out).
  if (t.has_latlon() || t.lat() != 0 || t.lon() != 0) {
    if (!Finite(t.lat()) || t.lat() < -90 || t.lat() > 90) {
      return bad(absl::StrCat("lat ", t.lat(), " is not within [-90, 90] degrees"));
    }
    if (!Finite(t.lon()) || t.lon() < -180 || t.lon() > 180) {
      return bad(absl::StrCat("lon ", t.lon(), " is not within [-180, 180] degrees"));
    }
    out.lat = t.lat();
    out.lon = t.lon();
  }
  if (!out.x && !out.lat) return bad("needs a position [x, y(, z)] or lat/lon");
  if (!t.source().empty() && t.source() != "imported") {
    return bad(absl::StrCat("source '", t.source(), "' cannot be imported (output only)"));
  }
  return out;
}

}  // namespace

absl::StatusOr<v1::ImportTreesResponse> ServiceCore::ImportTrees(const Principal& p,
                                                                 const v1::ImportTreesRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.orchard()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_UPLOADER, r.orchard()));
  if (r.trees().empty()) return absl::InvalidArgumentError("no trees to import");
  if (r.trees_size() > kMaxTreesPerImport) {
    return absl::InvalidArgumentError(
        absl::StrCat(r.trees_size(), " trees in one import; at most ", kMaxTreesPerImport));
  }
  std::vector<store::TreeRecord> trees;
  trees.reserve(r.trees_size());
  std::set<std::string> ids;
  for (int i = 0; i < r.trees_size(); ++i) {
    ORCHARD_ASSIGN_OR_RETURN(store::TreeRecord t, ToRecord(r.trees(i), i));
    if (!ids.insert(t.name).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("trees[", i, "]: tree id '", t.name, "' appears twice"));
    }
    trees.push_back(std::move(t));
  }
  absl::StatusOr<store::OrchardRecord> orchard = store_->CreateOrchard(r.orchard());
  if (absl::IsAlreadyExists(orchard.status())) orchard = store_->GetOrchard(r.orchard());
  if (!orchard.ok()) return orchard.status();
  if (r.replace()) {
    ORCHARD_RETURN_IF_ERROR(store_->ReplaceTrees(orchard->id, trees));
  } else {
    ORCHARD_RETURN_IF_ERROR(store_->MergeTrees(orchard->id, trees));
  }
  ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord after, store_->GetOrchard(r.orchard()));
  v1::ImportTreesResponse out;
  out.set_orchard(after.name);
  out.set_tree_count(after.tree_count);
  return out;
}

absl::StatusOr<v1::ListTreesResponse> ServiceCore::ListTrees(const Principal& p,
                                                             const v1::ListTreesRequest& r) {
  ORCHARD_RETURN_IF_ERROR(ValidateOrchardName(r.orchard()));
  ORCHARD_RETURN_IF_ERROR(Authorize(p, v1::ROLE_VIEWER, r.orchard()));
  ORCHARD_ASSIGN_OR_RETURN(store::OrchardRecord orchard, store_->GetOrchard(r.orchard()));
  ORCHARD_ASSIGN_OR_RETURN(
      int size, PageSize(r.page_size(), limits_.default_page_size, limits_.max_page_size));
  const std::string fingerprint = absl::StrCat("trees/", r.orchard());
  ORCHARD_ASSIGN_OR_RETURN(int64_t after, DecodePageToken(r.page_token(), fingerprint));
  ORCHARD_ASSIGN_OR_RETURN(std::vector<store::TreeRecord> rows,
                           store_->ListTreesPage(orchard.id, {after, size + 1}));
  v1::ListTreesResponse out;
  out.set_next_page_token(
      FillPage(rows, size, fingerprint, [&](const auto& t) { *out.add_trees() = ToProto(t); }));
  return out;
}

}  // namespace orchard::api
