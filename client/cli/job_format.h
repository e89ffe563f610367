#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "orchard/v1/job.pb.h"

namespace orchard::cli {

// "queued", "running", "succeeded", "failed", "cancelled".
std::string JobStateName(orchard::v1::JobState state);
// "localize", "associate".
std::string JobKindName(orchard::v1::JobKind kind);
bool IsTerminal(orchard::v1::JobState state);

// The --json form of a job (states and kinds by their short names).
nlohmann::json JobToJson(const orchard::v1::Job& job);

// The `jobs list` table's columns and one job's cells.
std::vector<std::string> JobTableHeader();
std::vector<std::string> JobTableRow(const orchard::v1::Job& job);

// The `jobs show` text: one "key: value" line per field.
std::string JobDetailText(const orchard::v1::Job& job);

// "job 12 failed: <message> (<CODE>)"-style one-line error text, without the code.
std::string JobFailureText(const orchard::v1::Job& job);

}  // namespace orchard::cli
