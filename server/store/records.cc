#include "server/store/records.h"

namespace orchard::store {
namespace {

template <typename E, size_t N>
std::optional<E> Lookup(const char* const (&names)[N], const std::string& s) {
  for (size_t i = 0; i < N; ++i) {
    if (s == names[i]) return static_cast<E>(i);
  }
  return std::nullopt;
}

constexpr const char* kSessionStates[] = {"queued", "processing", "done", "failed"};
constexpr const char* kJobKinds[] = {"localize", "associate"};
constexpr const char* kJobStates[] = {"queued", "running", "succeeded", "failed", "cancelled"};
constexpr const char* kRoles[] = {"", "viewer", "uploader", "admin"};

}  // namespace

const char* ToString(SessionState s) { return kSessionStates[static_cast<int>(s)]; }
const char* ToString(JobKind k) { return kJobKinds[static_cast<int>(k)]; }
const char* ToString(JobState s) { return kJobStates[static_cast<int>(s)]; }
const char* ToString(Role r) { return kRoles[static_cast<int>(r)]; }

std::optional<SessionState> SessionStateFromString(const std::string& s) {
  return Lookup<SessionState>(kSessionStates, s);
}
std::optional<JobKind> JobKindFromString(const std::string& s) {
  return Lookup<JobKind>(kJobKinds, s);
}
std::optional<JobState> JobStateFromString(const std::string& s) {
  return Lookup<JobState>(kJobStates, s);
}
std::optional<Role> RoleFromString(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return Lookup<Role>(kRoles, s);
}

}  // namespace orchard::store
