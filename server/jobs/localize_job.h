#pragma once

#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "geometry/rig_calibration.h"
#include "localize/localize_options.h"
#include "server/bag/sensor_profile.h"
#include "server/jobs/job_context.h"

namespace orchard::jobs {

struct LocalizeJobConfig {
  bag::SensorProfile profile = bag::SensorProfile::OrchardRig();
  // A calibration file's rig (orchardd --calibration): used for what the bags do not carry.
  std::optional<geometry::RigCalibration> calibration;
};

// The job's options: defaults, the segmentation backend chosen by what the bags carry (their
// masks, else the built-in segmenter), then the job's parameters (params_json) by key.
absl::StatusOr<localize::LocalizeOptions> JobOptions(const store::JobRecord& job,
                                                     bool masks_available);

// The session job (METHOD.md section B): streams the session's bags through the 3D
// localization and stores fruits, observations, sizes, trees, parameters and stage timings in
// one transaction (replacing any earlier result of the session). Fails naming the bag, topic
// and time when the input cannot be used; nothing partial is stored.
absl::Status RunLocalizeJob(JobContext& ctx, const LocalizeJobConfig& config);

}  // namespace orchard::jobs
