#pragma once
// `orchard export --format geojson|ply`: fruits on the earth (GeoJSON, RFC 7946: WGS84
// lon/lat) or as a point cloud (PLY), through each session's GPS georeference.

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "orchard/v1/query.pb.h"

namespace orchard::cli {

struct GeoJsonExport {
  nlohmann::ordered_json document;   // a FeatureCollection, one Point per fruit
  std::vector<std::string> skipped;  // sessions with fruits but no georeference ("S2 2024-07-04")
};

// FailedPrecondition when no session with fruits has a georeference.
absl::StatusOr<GeoJsonExport> ExportToGeoJson(const orchard::v1::ExportResponse& response);

// ASCII PLY, a vertex per fruit (x y z, diameter_m, session index, a colour per session). In
// one east-north-up frame about the first session's GPS origin when every session with fruits
// has a georeference, else in each session's own map frame (a header comment says which).
void WriteExportPly(const orchard::v1::ExportResponse& response, std::ostream& out);

}  // namespace orchard::cli
