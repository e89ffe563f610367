#include "client/cli/session_format.h"

#include "client/cli/output.h"

namespace orchard::cli {

namespace v1 = ::orchard::v1;

std::string SessionStateName(v1::SessionState state) {
  switch (state) {
    case v1::SESSION_STATE_QUEUED:
      return "queued";
    case v1::SESSION_STATE_PROCESSING:
      return "processing";
    case v1::SESSION_STATE_DONE:
      return "done";
    case v1::SESSION_STATE_FAILED:
      return "failed";
    default:
      return "unspecified";
  }
}

nlohmann::json SessionToJson(const v1::Session& session) {
  nlohmann::json bags = nlohmann::json::array();
  for (const v1::Bag& bag : session.bags()) {
    bags.push_back({{"id", bag.id()},
                    {"sha256", bag.sha256()},
                    {"size_bytes", bag.size_bytes()},
                    {"file_name", bag.file_name()}});
  }
  return {{"id", session.id()},
          {"orchard", session.orchard()},
          {"date", session.date()},
          {"row", session.row()},
          {"state", SessionStateName(session.state())},
          {"fruit_count", session.fruit_count()},
          {"job", session.job()},
          {"bags", bags},
          {"create_time", FormatTimestamp(session.create_time())}};
}

}  // namespace orchard::cli
