// Copyright 2024 Orchard4D authors.
//
// A reader for the small YAML subset of calibration files: block mappings
// nested by indentation, plain and quoted scalars, comments. Sequences,
// flow collections ([...], {...}) and block scalars (|, >) are kept as their
// raw text under their key. Enough for rig.yaml; not a general YAML parser.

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
