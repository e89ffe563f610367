#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "knobs.h"

namespace orchard::sim {

// Knob defaults of a named scenario: tiny, row, season.
absl::StatusOr<SimKnobs> ScenarioKnobs(const std::string& name);
std::vector<std::string> ScenarioNames();

// Session dates (YYYY-MM-DD): the real dataset's visits, the last `count` of them, extended
// by two-week steps when more are asked for.
std::vector<std::string> SessionDates(int count);
int DayOfYear(const std::string& date);
// Seconds since the Unix epoch of 00:00 UTC on the date.
int64_t EpochSeconds(const std::string& date);

}  // namespace orchard::sim
