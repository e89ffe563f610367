// Copyright 2024 Orchard4D authors.
//
// JSON form of a bag's inspection, as printed by `orchard inspect --json`
// (one object per bag inside {"bags": [...]}).

#ifndef ORCHARD_SERVER_BAG_BAG_JSON_H_
#define ORCHARD_SERVER_BAG_BAG_JSON_H_

#include <string>

#include "absl/status/status.h"
#include "nlohmann/json.hpp"
#include "server/bag/bag_assessment.h"
#include "server/bag/bag_summary.h"

namespace orchard::bag {

// {"path", "size_bytes", "version", "start_time", "end_time", "duration_s",
//  "message_count", "connection_count", "chunk_count", "compression": [...],
//  "topics": [{"name", "type", "types", "connections", "messages",
//              "first_time", "last_time", "rate_hz", "max_gap_s"}],
//  "processable", "lidar_source", "segmentation",
//  "inputs": [{"input", "description", "expected_types", "state",
//              "profile_topic", "topic", "type", "substituted", "note",
//              "messages", "rate_hz"}],
//  "ignored_topics", "errors", "warnings"}
// Times are seconds since the Unix epoch (record times from the index).
// Topic names come from the file and need not be UTF-8: dump with
// nlohmann::json::error_handler_t::replace.
nlohmann::json ToJson(const BagSummary& summary, const BagAssessment& assessment);

// For a bag that could not be read: {"path", "processable": false,
// "error": {"code": "DATA_LOSS", "message": "..."}}.
nlohmann::json ErrorToJson(const std::string& path, const absl::Status& status);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_BAG_JSON_H_
