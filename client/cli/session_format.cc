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
  nlohmann::json out = {{"id", session.id()},
                        {"orchard", session.orchard()},
                        {"date", session.date()},
                        {"row", session.row()},
                        {"state", SessionStateName(session.state())},
                        {"fruit_count", session.fruit_count()},
                        {"job", session.job()},
                        {"bags", bags},
                        {"create_time", FormatTimestamp(session.create_time())}};
  if (session.has_georeference()) {
    const v1::Georeference& g = session.georeference();
    out["georeference"] = {{"origin", {g.origin_lat(), g.origin_lon(), g.origin_alt_m()}},
                           {"yaw_rad", g.yaw_rad()},
                           {"translation_m", {g.east_m(), g.north_m(), g.up_m()}},
                           {"rms_m", g.rms_m()},
                           {"fixes", g.fixes()},
                           {"inliers", g.inliers()}};
  }
  return out;
}

}  // namespace orchard::cli
