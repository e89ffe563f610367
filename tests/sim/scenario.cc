#include "scenario.h"

#include <cstdio>

#include "absl/strings/str_cat.h"

namespace orchard::sim {
namespace {

int64_t DaysFromCivil(int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int64_t>(doe) - 719468;
}

std::string CivilFromDays(int64_t z) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t y = static_cast<int64_t>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  const unsigned d = doy - (153 * mp + 2) / 5 + 1;
  const unsigned m = mp < 10 ? mp + 3 : mp - 9;
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%04d-%02u-%02u", static_cast<int>(y + (m <= 2)), m, d);
  return buffer;
}

int64_t DaysOf(const std::string& date) {
  int y = 0;
  unsigned m = 0, d = 0;
  std::sscanf(date.c_str(), "%d-%u-%u", &y, &m, &d);
  return DaysFromCivil(y, m, d);
}

}  // namespace

std::vector<std::string> ScenarioNames() { return {"tiny", "row", "season"}; }

absl::StatusOr<SimKnobs> ScenarioKnobs(const std::string& name) {
  SimKnobs knobs;
  if (name == "tiny") {
    knobs.rows = 1;
    knobs.trees_per_row = 3;
    knobs.sessions = 2;
    knobs.lidar_columns = 512;
    knobs.camera_scale = 0.2;
    knobs.camera_rate_hz = 5;
    knobs.walk_speed_mps = 1.0;
    knobs.row_end_margin_m = 0.5;
    knobs.start_offset_m = 0.5;
  } else if (name == "row") {
    knobs.rows = 1;
    knobs.trees_per_row = 10;
    knobs.sessions = 4;
    knobs.lidar_columns = 1024;
    knobs.camera_scale = 0.4;
    knobs.camera_rate_hz = 5;
  } else if (name == "season") {
    knobs.rows = 2;
    knobs.trees_per_row = 30;
    knobs.sessions = 5;
    knobs.lidar_columns = 512;
    knobs.camera_scale = 0.4;
    knobs.camera_rate_hz = 5;
    knobs.walk_speed_mps = 1.0;
  } else {
    return absl::NotFoundError(absl::StrCat("unknown scenario ", name, " (tiny, row, season)"));
  }
  return knobs;
}

std::vector<std::string> SessionDates(int count) {
  const std::vector<std::string> real = {"2024-04-16", "2024-05-24", "2024-06-12",
                                         "2024-07-04", "2024-07-19", "2024-08-13"};
  std::vector<std::string> dates;
  const int from_real = std::min<int>(count, static_cast<int>(real.size()));
  dates.assign(real.end() - from_real, real.end());
  while (static_cast<int>(dates.size()) < count) {
    dates.push_back(CivilFromDays(DaysOf(dates.back()) + 14));
  }
  return dates;
}

int DayOfYear(const std::string& date) {
  return static_cast<int>(DaysOf(date) - DaysOf(date.substr(0, 4) + "-01-01")) + 1;
}

int64_t EpochSeconds(const std::string& date) { return DaysOf(date) * 86400; }

}  // namespace orchard::sim
