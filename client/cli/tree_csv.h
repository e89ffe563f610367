#pragma once

// The tree layout CSV of `orchard trees import` (../shared/INTERFACES.md):
//
//   tree_id,row,x,y[,z]     map-frame metres (the first session's odometry frame)
//   tree_id,row,lat,lon     WGS84 degrees
//
// A header line is optional. With a header, the columns are found by name in
// any order (tree_id|id|tree, row, x, y, z, lat|latitude, lon|lng|longitude;
// case-insensitive) and x/y versus lat/lon is read from it. Without a header,
// 5 columns are tree_id,row,x,y,z and 4 columns tree_id,row,x,y, or
// tree_id,row,lat,lon when `latlon` is set (the --latlon flag). Blank lines and
// lines starting with '#' are skipped; fields may be double-quoted; an empty z
// (or row) is allowed. Errors are one line: "trees.csv:7: x 'abc' is not a
// number".

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace orchard::cli {

struct CsvTree {
  int line = 0;  // 1-based line of the file
  std::string id;
  std::string row;
  std::optional<double> x, y, z;
  std::optional<double> lat, lon;
};

// Parses the CSV text; `source` names the file in error messages.
// INVALID_ARGUMENT on the first bad line (also for duplicate ids, ids outside
// [A-Za-z0-9._-]{1,64}, lat/lon out of range, and a file without trees).
absl::StatusOr<std::vector<CsvTree>> ParseTreeCsv(std::string_view text, bool latlon,
                                                  const std::string& source);

// Reads and parses a file (NOT_FOUND when it cannot be read).
absl::StatusOr<std::vector<CsvTree>> ReadTreeCsvFile(const std::string& path, bool latlon);

}  // namespace orchard::cli
