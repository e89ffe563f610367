#pragma once

// What the service estimated (the `orchard export --format json` document of
// ../shared/INTERFACES.md), as plain values.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace orchard::metrics {

struct EstimatedFruit {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // the session's odometry frame, metres
  std::optional<double> diameter_m;                    // empty: not sized
  std::string tree;                                    // empty: not assigned to a tree
  std::string identity;                                // empty: not associated
};

struct EstimatedSession {
  std::string id;
  std::string date;  // YYYY-MM-DD; pairs the session with the ground-truth session of that date
  std::vector<EstimatedFruit> fruits;
};

struct IdentityMember {
  std::string session;
  std::string fruit;
};

// One physical fruit followed across sessions: at most one member per session.
struct EstimatedIdentity {
  std::string id;
  std::vector<IdentityMember> members;
};

struct EstimatedMap {
  std::vector<EstimatedSession> sessions;
  std::vector<EstimatedIdentity> identities;
};

}  // namespace orchard::metrics
