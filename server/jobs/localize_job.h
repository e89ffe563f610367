#pragma once

#include "absl/status/status.h"
#include "server/bag/sensor_profile.h"
#include "server/jobs/job_context.h"

namespace orchard::jobs {

// The session job: reads the session's bags and stores what they hold (topics,
// types, counts, time range); fails naming the bag and problem when a bag is
// unreadable or lacks what the pipeline needs. Results replace any earlier
// (partial) result of the session in one transaction.
absl::Status RunLocalizeJob(JobContext& ctx, const bag::SensorProfile& profile);

}  // namespace orchard::jobs
