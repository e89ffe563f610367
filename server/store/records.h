#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace orchard::store {

// Plain rows as the store hands them out; ids are the integer primary keys.
struct OrchardRecord {
  int64_t id = 0;
  std::string name;
  int64_t create_time_ms = 0;
  int32_t session_count = 0;
  int32_t tree_count = 0;
};

// A tree of an orchard's layout. Positions are in the first session's map
// frame (metres), lat/lon WGS84 degrees; a tree has x/y, lat/lon or both.
struct TreeRecord {
  int64_t id = 0;
  int64_t orchard_id = 0;
  std::string name;
  std::string row;  // empty: no row
  std::optional<double> x, y, z;
  std::optional<double> lat, lon;
  std::string source = "imported";  // "imported" or "detected"
};

struct BagRecord {
  int64_t id = 0;
  std::string sha256;
  int64_t size_bytes = 0;
  std::string path;       // relative to the data dir
  std::string file_name;  // as uploaded (set when read through a session)
};

struct UploadRecord {
  int64_t id = 0;
  int64_t orchard_id = 0;
  std::string orchard;
  std::string file_name;
  int64_t size_bytes = 0;
  std::string sha256;
  int64_t committed_size = 0;
  bool complete = false;
  std::optional<int64_t> bag_id;
};

enum class SessionState { kQueued, kProcessing, kDone, kFailed };
const char* ToString(SessionState s);
std::optional<SessionState> SessionStateFromString(const std::string& s);

// Where a session's map frame lies on the earth (its localization job's GPS fit): a map point p
// is R(yaw) p + (east, north, up) in east-north-up metres about the origin.
struct SessionGeoreference {
  double origin_lat = 0.0, origin_lon = 0.0, origin_alt_m = 0.0;
  double yaw_rad = 0.0;
  double east_m = 0.0, north_m = 0.0, up_m = 0.0;
  double rms_m = 0.0;
  int64_t fixes = 0, inliers = 0;
};

struct SessionRecord {
  int64_t id = 0;
  int64_t orchard_id = 0;
  std::string orchard;
  std::string date;
  std::string row;
  SessionState state = SessionState::kQueued;
  std::vector<BagRecord> bags;
  int64_t fruit_count = 0;
  int64_t latest_job_id = 0;
  int64_t create_time_ms = 0;
  std::optional<SessionGeoreference> georeference;
};

enum class JobKind { kLocalize, kAssociate };
enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
const char* ToString(JobKind k);
const char* ToString(JobState s);
std::optional<JobKind> JobKindFromString(const std::string& s);
std::optional<JobState> JobStateFromString(const std::string& s);
inline bool IsTerminal(JobState s) {
  return s == JobState::kSucceeded || s == JobState::kFailed || s == JobState::kCancelled;
}

// The message of a job queued and not yet claimed.
inline constexpr char kJobWaitingForAWorker[] = "waiting for a worker";

struct JobRecord {
  int64_t id = 0;
  JobKind kind = JobKind::kLocalize;
  JobState state = JobState::kQueued;
  int64_t orchard_id = 0;
  std::string orchard;
  std::optional<int64_t> session_id;
  std::string stage;
  double fraction = 0;
  std::string message;
  int error_code = 0;
  std::string error_message;
  std::string result_json = "{}";
  std::string params_json = "{}";
  int attempts = 0;
  bool cancel_requested = false;
  int64_t create_time_ms = 0;
  int64_t start_time_ms = 0;
  int64_t end_time_ms = 0;
};

struct JobFilter {
  std::optional<int64_t> orchard_id;
  std::optional<int64_t> session_id;
  std::optional<JobState> state;
  std::vector<std::string> orchard_scope;  // empty: all
};

struct BagTopicRecord {
  int64_t bag_id = 0;
  std::string topic;
  std::string type;
  int64_t messages = 0;
  std::optional<double> first_stamp;
  std::optional<double> last_stamp;
};

struct ObservationRecord {
  int64_t frame = 0;
  double stamp = 0;
  double box_x0 = 0, box_y0 = 0, box_x1 = 0, box_y1 = 0;
  double u = 0, v = 0;
};

struct FruitRecord {
  int64_t id = 0;
  int64_t session_id = 0;
  std::optional<int64_t> tree_id;
  std::string tree;  // tree name, when read
  double x = 0, y = 0, z = 0;
  std::optional<double> diameter_m;
  std::optional<double> diameter_sigma_m;
  int32_t observation_count = 0;
  std::optional<int64_t> identity_id;
  std::string size_method;
  int32_t size_points = 0;
  std::vector<ObservationRecord> observations;  // written on insert; not read back in lists
};

struct FruitFilter {
  int64_t orchard_id = 0;
  std::optional<int64_t> session_id;
  std::optional<std::string> tree;
};

enum class CountGrouping { kSession, kRow, kTree };

struct CountRecord {
  int64_t session_id = 0;
  std::string date;
  std::string row;
  std::string tree;
  int64_t count = 0;
  double mean_diameter_m = 0;  // over the sized fruits; 0 when none
  int64_t sized = 0;
};

struct IdentityRecord {
  int64_t id = 0;
  struct Member {
    int64_t session_id;
    int64_t fruit_id;
  };
  struct Link {
    int64_t from_fruit;
    int64_t to_fruit;
    double confidence;
  };
  std::vector<Member> members;
  std::vector<Link> links;
};

enum class Role { kViewer = 1, kUploader = 2, kAdmin = 3 };
const char* ToString(Role r);
std::optional<Role> RoleFromString(const std::string& s);

struct TokenRecord {
  int64_t id = 0;
  std::string name;
  std::string hash;
  Role role = Role::kViewer;
  std::string orchard;
  int64_t create_time_ms = 0;
};

// What a localization job stores, in one transaction that also removes any
// earlier (partial) result of the same session.
// A tree the localization job found (trunk detection); added to the orchard's trees as
// 'detected' when no tree of that name exists yet (imported layouts take precedence).
struct DetectedTreeRecord {
  std::string name;
  std::string row;
  double x = 0, y = 0, z = 0;
};

struct LocalizeResult {
  int64_t job_id = 0;
  int64_t session_id = 0;
  std::vector<BagTopicRecord> topics;
  // FruitRecord::tree names a tree of the orchard (imported, or one of detected_trees);
  // tree_id is resolved from it when unset.
  std::vector<FruitRecord> fruits;
  std::vector<DetectedTreeRecord> detected_trees;
  std::vector<std::pair<std::string, double>> stage_seconds;
  std::string session_summary_json = "{}";
  std::string job_result_json = "{}";
};

}  // namespace orchard::store
