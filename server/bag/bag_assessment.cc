// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_assessment.h"

#include <algorithm>
#include <cstdlib>
#include <set>
#include <string_view>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace orchard::bag {
namespace {

std::string_view LastComponent(std::string_view topic) {
  const size_t slash = topic.rfind('/');
  return slash == std::string_view::npos ? topic : topic.substr(slash + 1);
}

std::string Describe(const PipelineInputSpec& spec, const std::string& topic) {
  return absl::StrCat(topic, " (", spec.AcceptedTypesText(), ")");
}

// Picks the topic for one input: the profile's, or one found by discovery.
class TopicResolver {
 public:
  TopicResolver(const BagSummary& summary, const SensorProfile& profile)
      : summary_(summary), profile_(profile) {
    for (const PipelineInputSpec& spec : PipelineInputSpecs()) {
      const std::string& topic = profile.*spec.topic;
      if (!topic.empty()) claimed_.insert(topic);
    }
    claimed_.insert(profile.excluded_topics.begin(), profile.excluded_topics.end());
  }

  InputAssessment Resolve(const PipelineInputSpec& spec) {
    InputAssessment result;
    result.input = spec.input;
    result.profile_topic = profile_.*spec.topic;
    if (result.profile_topic.empty()) {
      result.state = InputState::kDisabled;
      result.note = "disabled by the sensor profile";
      return result;
    }
    const TopicSummary* wanted = summary_.FindTopic(result.profile_topic);
    std::string problem;
    if (wanted == nullptr) {
      problem = absl::StrCat(Describe(spec, result.profile_topic), " is not in the bag");
    } else if (!spec.Accepts(wanted->datatype)) {
      problem = absl::StrCat(result.profile_topic, " is ", wanted->datatype, ", expected ",
                             spec.AcceptedTypesText());
    } else if (wanted->message_count == 0) {
      problem = absl::StrCat(result.profile_topic, " has no messages");
    } else {
      Use(*wanted, &result);
      return result;
    }
    result.state = wanted == nullptr ? InputState::kMissing : InputState::kUnusable;
    if (wanted != nullptr) {
      result.topic = wanted->name;
      result.datatype = wanted->datatype;
      result.message_count = wanted->message_count;
    }
    result.note = problem;

    if (!profile_.discover_topics_by_type || spec.discovery == TopicDiscovery::kNone) {
      return result;
    }
    std::vector<const TopicSummary*> candidates;
    for (const TopicSummary& topic : summary_.topics) {
      if (spec.Accepts(topic.datatype) && topic.message_count > 0 &&
          claimed_.count(topic.name) == 0) {
        candidates.push_back(&topic);
      }
    }
    const bool unique_type = spec.discovery == TopicDiscovery::kByType && candidates.size() == 1;
    if (!unique_type) {
      const std::string_view name = LastComponent(result.profile_topic);
      std::vector<const TopicSummary*> same_name;
      for (const TopicSummary* topic : candidates) {
        if (LastComponent(topic->name) == name) same_name.push_back(topic);
      }
      if (same_name.size() != 1 && spec.discovery == TopicDiscovery::kByType &&
          candidates.size() > 1) {
        std::vector<std::string> names;
        for (const TopicSummary* topic : candidates) {
          names.push_back(topic->name);
        }
        result.note = absl::StrCat(problem, "; candidates: ", absl::StrJoin(names, ", "), " (set ",
                                   spec.profile_field, " in the calibration file)");
        return result;
      }
      candidates = same_name;
    }
    if (candidates.size() != 1) return result;
    result = InputAssessment{};
    result.input = spec.input;
    result.profile_topic = profile_.*spec.topic;
    Use(*candidates.front(), &result);
    result.substituted = true;
    result.note = problem;  // why the profile topic was not used
    return result;
  }

 private:
  void Use(const TopicSummary& topic, InputAssessment* result) {
    result->state = InputState::kUsed;
    result->topic = topic.name;
    result->datatype = topic.datatype;
    result->message_count = topic.message_count;
    result->rate_hz = topic.rate_hz;
    claimed_.insert(topic.name);
  }

  const BagSummary& summary_;
  const SensorProfile& profile_;
  std::set<std::string> claimed_;
};

class Assessor {
 public:
  Assessor(const BagSummary& summary, const SensorProfile& profile, bool poses_from_lidar,
           BagAssessment* out)
      : summary_(summary), profile_(profile), poses_from_lidar_(poses_from_lidar), out_(*out) {}

  void Run() {
    out_.path = summary_.path;
    TopicResolver resolver(summary_, profile_);
    for (const PipelineInputSpec& spec : PipelineInputSpecs()) {
      out_.inputs.push_back(resolver.Resolve(spec));
    }
    NoteSubstitutions();
    AssessLidar();
    AssessRequired(PipelineInput::kImage);
    if (poses_from_lidar_) {
      MarkUnused(PipelineInput::kOdometry,
                 "poses from the built-in LiDAR odometry (odometry.source=lidar)");
    } else {
      AssessRequired(PipelineInput::kOdometry);
    }
    AssessOptional();
    AssessRates();
    AssessTimeOverlap();
    AssessTopics();
    out_.processable = out_.errors.empty();
  }

 private:
  InputAssessment& At(PipelineInput input) {
    for (InputAssessment& assessment : out_.inputs) {
      if (assessment.input == input) return assessment;
    }
    std::abort();  // Run() fills one entry per spec.
  }
  bool Used(PipelineInput input) { return At(input).state == InputState::kUsed; }
  // Another source serves `input`: a present topic becomes kUnused, and an
  // absent one is noted as not needed.
  void MarkUnused(PipelineInput input, const std::string& why) {
    InputAssessment& assessment = At(input);
    if (assessment.state == InputState::kUsed) {
      assessment.state = InputState::kUnused;
      assessment.note = why;
    } else if (assessment.state == InputState::kMissing) {
      assessment.note = absl::StrCat("not needed: ", why);
    }
  }
  void Warn(std::string warning) { out_.warnings.push_back(std::move(warning)); }
  void Fail(std::string error) { out_.errors.push_back(std::move(error)); }

  void NoteSubstitutions() {
    for (const InputAssessment& input : out_.inputs) {
      if (!input.substituted) continue;
      Warn(absl::StrCat(input.spec().description, ": using ", input.topic, " (", input.datatype,
                        ") because ", input.note));
    }
  }

  void AssessLidar() {
    const size_t errors_before = out_.errors.size();
    DecideLidarSource();
    if (out_.errors.size() != errors_before) return;  // notes are in the error
    for (PipelineInput input : {PipelineInput::kLidarPoints, PipelineInput::kLidarPackets,
                                PipelineInput::kLidarMetadata}) {
      const InputAssessment& assessment = At(input);
      if (assessment.state == InputState::kUnusable) {
        Warn(absl::StrCat(assessment.spec().description, ": ", assessment.note, " (ignored)"));
      }
    }
  }

  void DecideLidarSource() {
    const InputAssessment& points = At(PipelineInput::kLidarPoints);
    const InputAssessment& packets = At(PipelineInput::kLidarPackets);
    const InputAssessment& metadata = At(PipelineInput::kLidarMetadata);
    if (points.state == InputState::kUsed) {
      out_.lidar_source = "points";
      const std::string why = absl::StrCat("LiDAR points on ", points.topic, " are used");
      MarkUnused(PipelineInput::kLidarPackets, why);
      MarkUnused(PipelineInput::kLidarMetadata, why);
      return;
    }
    if (packets.state == InputState::kUsed && metadata.state == InputState::kUsed) {
      out_.lidar_source = "ouster_packets";
      return;
    }
    std::string error = absl::StrCat("no LiDAR source: ", points.note);
    if (packets.state == InputState::kUsed) {
      absl::StrAppend(&error, "; the Ouster packets on ", packets.topic,
                      " need the sensor metadata, but ", metadata.note);
      MarkUnused(PipelineInput::kLidarPackets, "no sensor metadata");
    } else if (packets.state != InputState::kDisabled) {
      absl::StrAppend(&error, "; no Ouster packets either: ", packets.note);
    }
    Fail(std::move(error));
  }

  void AssessRequired(PipelineInput input) {
    const InputAssessment& assessment = At(input);
    if (assessment.state == InputState::kUsed) return;
    Fail(absl::StrCat("no ", assessment.spec().description, ": ", assessment.note,
                      input == PipelineInput::kOdometry
                          ? " (or let the job compute them from the LiDAR: --param "
                            "odometry.source=lidar)"
                          : ""));
  }

  void AssessOptional() {
    // Calibration and mask warnings matter only once there are images.
    const bool images = Used(PipelineInput::kImage);
    const InputAssessment& info = At(PipelineInput::kCameraInfo);
    if (images && info.state != InputState::kUsed && info.state != InputState::kDisabled &&
        !profile_.camera_intrinsics_provided) {
      Warn(absl::StrCat("no camera intrinsics: ", info.note,
                        "; a calibration profile with the camera intrinsics "
                        "is needed (--calibration)"));
    }

    const InputAssessment& masks = At(PipelineInput::kMasks);
    const InputAssessment& image = At(PipelineInput::kImage);
    if (masks.state == InputState::kUsed) {
      out_.segmentation_source = "masks";
      if (image.state == InputState::kUsed && masks.message_count * 2 < image.message_count) {
        Warn(absl::StrCat("only ", masks.message_count, " fruit masks on ", masks.topic, " for ",
                          image.message_count, " images: frames without masks have no detections"));
      }
    } else {
      out_.segmentation_source = "builtin";
      if (images && masks.state != InputState::kDisabled) {
        Warn(absl::StrCat("no fruit masks: ", masks.note, "; the built-in segmenter will be used"));
      }
    }

    const InputAssessment& imu = At(PipelineInput::kImu);
    const InputAssessment& imu_packets = At(PipelineInput::kImuPackets);
    if (imu.state == InputState::kUsed) {
      MarkUnused(PipelineInput::kImuPackets,
                 absl::StrCat("IMU messages on ", imu.topic, " are used"));
    } else if (imu_packets.state == InputState::kUsed) {
      // Decoded (fusion/ouster_packets.h, LEGACY IMU profile).
    } else if (imu.state != InputState::kDisabled) {
      Warn(absl::StrCat("no IMU: ", imu.note, "; scans are deskewed from odometry only"));
    }

    const InputAssessment& gps = At(PipelineInput::kGps);
    if (gps.state != InputState::kUsed && gps.state != InputState::kDisabled) {
      Warn(absl::StrCat("no GPS: ", gps.note,
                        "; tree layouts must be imported in the map frame "
                        "(x, y), not as lat/lon"));
    }

    const InputAssessment& tf = At(PipelineInput::kTfStatic);
    if (images && tf.state != InputState::kUsed && tf.state != InputState::kDisabled &&
        !profile_.extrinsic_provided) {
      Warn(absl::StrCat("no static transforms: ", tf.note,
                        "; the LiDAR-camera extrinsic must come from a "
                        "calibration profile"));
    }
  }

  void AssessRates() {
    for (const InputAssessment& input : out_.inputs) {
      if (input.state != InputState::kUsed) continue;
      const PipelineInputSpec& spec = input.spec();
      const TopicSummary* topic = summary_.FindTopic(input.topic);
      if (topic == nullptr || topic->message_count < 3 || topic->rate_hz <= 0.0) {
        continue;
      }
      if (spec.max_rate_hz > 0.0 &&
          (topic->rate_hz < spec.min_rate_hz || topic->rate_hz > spec.max_rate_hz)) {
        Warn(absl::StrFormat("%s on %s at %.3g Hz, outside the usual %g-%g Hz", spec.description,
                             topic->name, topic->rate_hz, spec.min_rate_hz, spec.max_rate_hz));
      }
      const double usual_gap = 1.0 / topic->rate_hz;
      if (topic->max_gap_s > std::max(1.0, 10.0 * usual_gap)) {
        Warn(absl::StrFormat("%s on %s: no messages for %.3f s from %.3f s after the start",
                             spec.description, topic->name, topic->max_gap_s,
                             NanosToSeconds(topic->max_gap_start_ns - summary_.start_time_ns)));
      }
    }
  }

  void AssessTimeOverlap() {
    std::vector<const TopicSummary*> streams;
    for (PipelineInput input : {PipelineInput::kLidarPoints, PipelineInput::kLidarPackets,
                                PipelineInput::kImage, PipelineInput::kOdometry}) {
      if (!Used(input)) continue;
      if (const TopicSummary* topic = summary_.FindTopic(At(input).topic)) {
        streams.push_back(topic);
      }
    }
    if (streams.size() < 3) return;  // A missing input is reported already.
    int64_t begin = streams.front()->first_time_ns;
    int64_t end = streams.front()->last_time_ns;
    double shortest = streams.front()->duration_s();
    std::vector<std::string> spans;
    for (const TopicSummary* topic : streams) {
      begin = std::max(begin, topic->first_time_ns);
      end = std::min(end, topic->last_time_ns);
      shortest = std::min(shortest, topic->duration_s());
      spans.push_back(
          absl::StrFormat("%s %.3f-%.3f s", topic->name,
                          NanosToSeconds(topic->first_time_ns - summary_.start_time_ns),
                          NanosToSeconds(topic->last_time_ns - summary_.start_time_ns)));
    }
    if (end < begin) {
      Fail(
          absl::StrCat("the LiDAR, image and pose streams never overlap in "
                       "time (",
                       absl::StrJoin(spans, ", "), "): no frame can be fused"));
    } else if (shortest > 0.0 && NanosToSeconds(end - begin) < 0.5 * shortest) {
      Warn(absl::StrFormat("the LiDAR, image and pose streams overlap for only %.3f s (%s)",
                           NanosToSeconds(end - begin), absl::StrJoin(spans, ", ")));
    }
  }

  void AssessTopics() {
    std::set<std::string> read;
    for (const InputAssessment& input : out_.inputs) {
      if (input.state == InputState::kUsed || input.state == InputState::kUnused) {
        read.insert(input.topic);
      }
    }
    for (const TopicSummary& topic : summary_.topics) {
      if (read.count(topic.name) == 0) out_.ignored_topics.push_back(topic.name);
      if (topic.message_count == 0) {
        Warn(absl::StrCat(topic.name, " has no messages"));
      }
      if (topic.datatypes.size() > 1) {
        Warn(absl::StrCat(topic.name, " carries several message types (",
                          absl::StrJoin(topic.datatypes, ", "), "); only ", topic.datatype,
                          " is considered"));
      }
    }
    if (summary_.message_count == 0) Warn("the bag holds no messages");
  }

  const BagSummary& summary_;
  const SensorProfile& profile_;
  bool poses_from_lidar_;
  BagAssessment& out_;
};

}  // namespace

const char* InputStateName(InputState state) {
  switch (state) {
    case InputState::kUsed:
      return "used";
    case InputState::kUnused:
      return "unused";
    case InputState::kMissing:
      return "missing";
    case InputState::kUnusable:
      return "unusable";
    case InputState::kDisabled:
      return "disabled";
  }
  return "unknown";
}

const InputAssessment& BagAssessment::Input(PipelineInput input) const {
  for (const InputAssessment& assessment : inputs) {
    if (assessment.input == input) return assessment;
  }
  static const InputAssessment* const kNone = new InputAssessment();
  return *kNone;
}

const std::string& BagAssessment::TopicFor(PipelineInput input) const {
  static const std::string* const kEmpty = new std::string();
  const InputAssessment& assessment = Input(input);
  return assessment.state == InputState::kUsed && assessment.input == input ? assessment.topic
                                                                            : *kEmpty;
}

BagAssessment Assess(const BagSummary& summary, const SensorProfile& profile,
                     bool poses_from_lidar) {
  BagAssessment assessment;
  Assessor(summary, profile, poses_from_lidar, &assessment).Run();
  return assessment;
}

absl::Status CheckProcessable(const BagAssessment& assessment) {
  if (assessment.processable) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrCat(
      assessment.path, " cannot be processed: ", absl::StrJoin(assessment.errors, "; ")));
}

}  // namespace orchard::bag
