// Copyright 2024 Orchard4D authors.

#include "server/bag/sensor_profile_file.h"

#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "nlohmann/json.hpp"

namespace orchard::bag {
namespace {

void Flatten(const nlohmann::json& node, const std::string& path, FlatConfig* out) {
  if (node.is_object()) {
    for (const auto& [key, value] : node.items()) {
      Flatten(value, path.empty() ? key : absl::StrCat(path, ".", key), out);
    }
  } else if (node.is_string()) {
    (*out)[path] = node.get<std::string>();
  } else if (node.is_null()) {
    (*out)[path] = "";
  } else {
    (*out)[path] = node.dump();
  }
}

struct TopicField {
  const char* name;  // the SensorProfile member's name
  std::string SensorProfile::*member;
  std::vector<std::string> extra_keys;  // beyond F, topics.F, topics.S, ...
};

std::vector<TopicField> TopicFields() {
  return {
      {"points_topic", &SensorProfile::points_topic, {"lidar.points_topic"}},
      {"image_topic", &SensorProfile::image_topic, {"camera.topic", "camera.image_topic"}},
      {"camera_info_topic",
       &SensorProfile::camera_info_topic,
       {"camera.info_topic", "camera.camera_info_topic"}},
      {"imu_topic", &SensorProfile::imu_topic, {"lidar.imu_topic"}},
      {"gps_topic", &SensorProfile::gps_topic, {"gps.topic"}},
      {"odometry_topic",
       &SensorProfile::odometry_topic,
       {"odometry.topic", "odometry_outputs_used_by_dataset_tools.odometry_topic"}},
      {"masks_topic", &SensorProfile::masks_topic, {"masks.topic"}},
      {"tf_static_topic", &SensorProfile::tf_static_topic, {}},
      {"lidar_packets_topic", &SensorProfile::lidar_packets_topic, {"lidar.lidar_packets_topic"}},
      {"lidar_metadata_topic", &SensorProfile::lidar_metadata_topic, {"lidar.metadata_topic"}},
      {"imu_packets_topic", &SensorProfile::imu_packets_topic, {"lidar.imu_packets_topic"}},
  };
}

bool IsNull(const std::string& value) { return value.empty() || value == "~" || value == "null"; }

}  // namespace

absl::StatusOr<FlatConfig> ParseFlatJson(const std::string& text) {
  nlohmann::json document = nlohmann::json::parse(text, nullptr, false);
  if (document.is_discarded()) {
    return absl::InvalidArgumentError("not valid JSON");
  }
  if (!document.is_object()) {
    return absl::InvalidArgumentError("the JSON document is not an object");
  }
  FlatConfig config;
  Flatten(document, "", &config);
  return config;
}

absl::StatusOr<SensorProfile> ApplySensorProfileOverrides(const FlatConfig& config,
                                                          const std::string& source,
                                                          const SensorProfile& base) {
  SensorProfile profile = base;
  for (const TopicField& field : TopicFields()) {
    const std::string name = field.name;
    const std::string short_name(absl::StripSuffix(name, "_topic"));
    std::vector<std::string> keys = {
        name, absl::StrCat("topics.", name), absl::StrCat("topics.", short_name),
        absl::StrCat("sensor_profile.", name), absl::StrCat("sensor_profile.", short_name)};
    keys.insert(keys.end(), field.extra_keys.begin(), field.extra_keys.end());
    const std::string* chosen = nullptr;
    std::string chosen_key;
    for (const std::string& key : keys) {
      auto it = config.find(key);
      if (it == config.end()) continue;
      if (chosen != nullptr && *chosen != it->second) {
        return absl::InvalidArgumentError(absl::StrCat(source, ": ", chosen_key, " and ", key,
                                                       " disagree ('", *chosen, "' vs '",
                                                       it->second, "')"));
      }
      chosen = &it->second;
      chosen_key = key;
    }
    if (chosen != nullptr) {
      profile.*field.member = IsNull(*chosen) ? "" : *chosen;
    }
  }
  for (const auto& [key, value] : config) {
    const std::string lower = absl::AsciiStrToLower(key);
    if (lower == "discover_topics_by_type" || lower == "sensor_profile.discover_topics_by_type") {
      if (value != "true" && value != "false") {
        return absl::InvalidArgumentError(
            absl::StrCat(source, ": ", key, " must be true or false, not '", value, "'"));
      }
      profile.discover_topics_by_type = value == "true";
    }
    if (absl::EndsWith(lower, "registered_cloud_topic") && !IsNull(value)) {
      profile.excluded_topics.push_back(value);
    }
    if (absl::StrContains(lower, "intrinsic") || absl::StrContains(lower, "camera_matrix")) {
      profile.camera_intrinsics_provided = true;
    }
    if (absl::StrContains(lower, "extrinsic")) {
      profile.extrinsic_provided = true;
    }
  }
  if (absl::Status valid = profile.Validate(); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(source, ": ", valid.message()));
  }
  return profile;
}

absl::StatusOr<SensorProfile> LoadSensorProfile(const std::string& path,
                                                const SensorProfile& base) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrCat("calibration file ", path, ": cannot be opened"));
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const bool json = absl::EndsWithIgnoreCase(path, ".json") ||
                    absl::StartsWith(absl::StripLeadingAsciiWhitespace(text), "{");
  absl::StatusOr<FlatConfig> config = json ? ParseFlatJson(text) : ParseSimpleYaml(text);
  if (!config.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", config.status().message()));
  }
  return ApplySensorProfileOverrides(*config, path, base);
}

}  // namespace orchard::bag
