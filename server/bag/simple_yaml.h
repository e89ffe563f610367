// Copyright 2024 Orchard4D authors.
//
// A reader for the small YAML subset of calibration files, flattened to
// dotted keys: block mappings nested by indentation, plain and quoted
// scalars, comments. Sequences, flow collections ([...], {...}, also over
// several lines) and block scalars (|, >) are kept as their text under their
// key. Enough for rig.yaml and the simulator's calibration.yaml.
// (common/geometry/yaml_subset.h parses the same subset into a tree for the
// core; this one stays here so server/bag builds on its own.)

#ifndef ORCHARD_SERVER_BAG_SIMPLE_YAML_H_
#define ORCHARD_SERVER_BAG_SIMPLE_YAML_H_

#include <map>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace orchard::bag {

// Dotted key path ("lidar.points_topic") -> scalar text ("/ouster/points").
using FlatConfig = std::map<std::string, std::string>;

// InvalidArgument("line N: ...") on text outside the subset.
absl::StatusOr<FlatConfig> ParseSimpleYaml(std::string_view text);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_SIMPLE_YAML_H_
