// Copyright 2024 Orchard4D authors.
//
// `orchard inspect BAG... [--calibration FILE] [--json]`: local, no server.
// The CLI's main parses the flags and calls RunInspect().

#ifndef ORCHARD_SERVER_BAG_INSPECT_REPORT_H_
#define ORCHARD_SERVER_BAG_INSPECT_REPORT_H_

#include <ostream>
#include <string>
#include <vector>

#include "server/bag/bag_assessment.h"
#include "server/bag/bag_summary.h"

namespace orchard::bag {

// Exit codes of RunInspect.
inline constexpr int kInspectOk = 0;             // every bag can be processed
inline constexpr int kInspectUnprocessable = 1;  // a bag is unreadable/lacking
inline constexpr int kInspectUsageError = 2;     // no bag, bad calibration

// The human report for one bag: size, format, compression, time range;
// a table of topics (type, messages, rate, first/last offset); a table of
// pipeline inputs (state, topic, note); LiDAR and segmentation sources;
// ignored topics; errors; warnings; and a closing verdict line.
std::string FormatInspectReport(const BagSummary& summary, const BagAssessment& assessment);

// Inspects each bag with the built-in rig profile, overridden by
// `calibration_file` when not empty (sensor_profile_file.h). Text mode writes
// one report per bag to `out`; json mode writes one document
// {"bags": [ToJson(...) or ErrorToJson(...), ...]} to `out`. Either way, each
// bag that cannot be read or processed gets a one-line error on `err`
// ("orchard inspect: PATH ..."). Returns one of the exit codes above.
int RunInspect(const std::vector<std::string>& bags, const std::string& calibration_file, bool json,
               std::ostream& out, std::ostream& err);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_INSPECT_REPORT_H_
