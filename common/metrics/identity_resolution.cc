#include "metrics/identity_resolution.h"

#include <map>
#include <utility>

#include "absl/strings/str_cat.h"

namespace orchard::metrics {

absl::StatusOr<std::vector<std::vector<std::string>>> ResolveIdentities(const EstimatedMap& map) {
  std::map<std::string, int> session_index;
  std::vector<std::map<std::string, int>> fruit_index(map.sessions.size());
  std::vector<std::vector<std::string>> identity(map.sessions.size());
  // (session, identity) -> fruit, to catch two fruits of one session in one identity.
  std::map<std::pair<int, std::string>, int> holder;
  for (int s = 0; s < static_cast<int>(map.sessions.size()); ++s) {
    const EstimatedSession& session = map.sessions[s];
    if (!session_index.emplace(session.id, s).second) {
      return absl::InvalidArgumentError(absl::StrCat("two sessions have the id ", session.id));
    }
    identity[s].resize(session.fruits.size());
    for (int f = 0; f < static_cast<int>(session.fruits.size()); ++f) {
      const EstimatedFruit& fruit = session.fruits[f];
      if (!fruit_index[s].emplace(fruit.id, f).second) {
        return absl::InvalidArgumentError(
            absl::StrCat("session ", session.id, " has two fruits with the id ", fruit.id));
      }
      if (fruit.identity.empty()) continue;
      if (!holder.emplace(std::make_pair(s, fruit.identity), f).second) {
        return absl::InvalidArgumentError(
            absl::StrCat("identity ", fruit.identity, " has two fruits in session ", session.id,
                         ": ", session.fruits[holder[{s, fruit.identity}]].id, " and ", fruit.id));
      }
      identity[s][f] = fruit.identity;
    }
  }
  for (const EstimatedIdentity& id : map.identities) {
    for (const IdentityMember& member : id.members) {
      const auto s = session_index.find(member.session);
      if (s == session_index.end()) {
        return absl::InvalidArgumentError(absl::StrCat("identity ", id.id, ": member session ",
                                                       member.session, " is not in the export"));
      }
      const auto f = fruit_index[s->second].find(member.fruit);
      if (f == fruit_index[s->second].end()) {
        return absl::InvalidArgumentError(absl::StrCat("identity ", id.id, ": member fruit ",
                                                       member.fruit, " is not in session ",
                                                       member.session));
      }
      std::string& current = identity[s->second][f->second];
      if (!current.empty() && current != id.id) {
        return absl::InvalidArgumentError(absl::StrCat("fruit ", member.fruit, " of session ",
                                                       member.session, " has identity ", current,
                                                       " but identity ", id.id, " lists it"));
      }
      const auto [it, inserted] = holder.emplace(std::make_pair(s->second, id.id), f->second);
      if (!inserted && it->second != f->second) {
        return absl::InvalidArgumentError(
            absl::StrCat("identity ", id.id, " has two members in session ", member.session));
      }
      current = id.id;
    }
  }
  return identity;
}

}  // namespace orchard::metrics
