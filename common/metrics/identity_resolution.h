#pragma once

// Which identity (4D track) each estimated fruit belongs to, from both places an export says it:
// the fruit's `identity` field and the `identities` list's members.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "metrics/estimate.h"

namespace orchard::metrics {

// result[s][f]: the identity of fruit f of map.sessions[s], empty when it has none. Invalid
// (InvalidArgument, naming the identity, session and fruit): a member naming an unknown session
// or fruit, a fruit whose `identity` field disagrees with the identity listing it, an identity
// with two members in one session, two fruits of one session with the same identity field, and
// duplicate session or fruit ids.
absl::StatusOr<std::vector<std::vector<std::string>>> ResolveIdentities(const EstimatedMap& map);

}  // namespace orchard::metrics
