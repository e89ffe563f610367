#pragma once

#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

namespace orchard::geometry {

// The subset of YAML that calibration files use: block mappings by indentation, scalars,
// flow sequences [a, b] and flow mappings {k: v}, block sequences of scalars, # comments.
struct YamlNode {
  enum class Kind { kNull, kScalar, kSequence, kMapping };
  Kind kind = Kind::kNull;
  std::string scalar;
  std::vector<YamlNode> items;
  std::vector<std::pair<std::string, YamlNode>> entries;

  const YamlNode* Find(const std::string& key) const;
};

absl::StatusOr<YamlNode> ParseYaml(const std::string& text);
absl::StatusOr<YamlNode> ReadYamlFile(const std::string& path);

absl::StatusOr<double> YamlDouble(const YamlNode& node);
absl::StatusOr<std::vector<double>> YamlDoubles(const YamlNode& node);

}  // namespace orchard::geometry
