#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "orchard/v1/session.pb.h"

namespace orchard::cli {

// "queued", "processing", "done", "failed" (the export schema's words).
std::string SessionStateName(orchard::v1::SessionState state);

// The --json form of a session.
nlohmann::json SessionToJson(const orchard::v1::Session& session);

}  // namespace orchard::cli
