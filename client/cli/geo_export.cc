#include "client/cli/geo_export.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>

#include "absl/strings/str_cat.h"
#include "geometry/georeference.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

std::optional<geometry::Georeference> FrameOf(const v1::Session& s) {
  if (!s.has_georeference()) return std::nullopt;
  const v1::Georeference& g = s.georeference();
  return geometry::Georeference::FromYawShift({g.origin_lat(), g.origin_lon(), g.origin_alt_m()},
                                              g.yaw_rad(), {g.east_m(), g.north_m(), g.up_m()});
}

Eigen::Vector3d Position(const v1::Fruit& f) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < std::min(3, f.position_size()); ++i) p[i] = f.position(i);
  return p;
}

std::string Label(const v1::Session& s) { return absl::StrCat(s.id(), " ", s.date()); }

}  // namespace

absl::StatusOr<GeoJsonExport> ExportToGeoJson(const v1::ExportResponse& response) {
  GeoJsonExport out;
  nlohmann::ordered_json features = nlohmann::ordered_json::array();
  bool any = false;
  for (const v1::ExportSession& es : response.sessions()) {
    if (es.fruits().empty()) continue;
    const std::optional<geometry::Georeference> frame = FrameOf(es.session());
    if (!frame) {
      out.skipped.push_back(Label(es.session()));
      continue;
    }
    any = true;
    for (const v1::Fruit& f : es.fruits()) {
      const geometry::Geodetic g = frame->ToGeodetic(Position(f));
      nlohmann::ordered_json properties = {{"session", es.session().id()},
                                           {"date", es.session().date()},
                                           {"diameter_m", f.diameter_m()},
                                           {"diameter_sigma_m", f.diameter_sigma_m()},
                                           {"tree", f.tree()},
                                           {"observations", f.observations()},
                                           {"identity", f.identity()}};
      features.push_back(
          {{"type", "Feature"},
           {"id", f.id()},
           {"geometry", {{"type", "Point"}, {"coordinates", {g.lon_deg, g.lat_deg, g.alt_m}}}},
           {"properties", properties}});
    }
  }
  if (!any) {
    return absl::FailedPreconditionError(absl::StrCat(
        "no session of ", response.orchard(),
        " with fruits has a GPS georeference (its bags need GPS fixes); GeoJSON needs lat/lon: "
        "export json, csv or ply instead"));
  }
  out.document = {{"type", "FeatureCollection"},
                  {"name", response.orchard()},
                  {"features", std::move(features)}};
  return out;
}

void WriteExportPly(const v1::ExportResponse& response, std::ostream& out) {
  static constexpr std::array<std::array<int, 3>, 8> kPalette = {{{230, 25, 75},
                                                                  {60, 180, 75},
                                                                  {0, 130, 200},
                                                                  {245, 130, 48},
                                                                  {145, 30, 180},
                                                                  {70, 240, 240},
                                                                  {240, 50, 230},
                                                                  {210, 245, 60}}};
  bool all_georeferenced = true;
  std::optional<geometry::LocalTangentPlane> common;
  int vertices = 0;
  for (const v1::ExportSession& es : response.sessions()) {
    if (es.fruits().empty()) continue;
    vertices += es.fruits_size();
    const std::optional<geometry::Georeference> frame = FrameOf(es.session());
    all_georeferenced = all_georeferenced && frame.has_value();
    if (frame && !common) common = frame->plane;
  }
  out << "ply\nformat ascii 1.0\ncomment orchard " << response.orchard() << "\n";
  if (all_georeferenced && common) {
    char origin[128];
    std::snprintf(origin, sizeof(origin), "%.9f %.9f %.3f", common->origin().lat_deg,
                  common->origin().lon_deg, common->origin().alt_m);
    out << "comment frame east-north-up metres about lat lon alt " << origin << "\n";
  } else {
    out << "comment frame each session's own map frame (not every session has a GPS "
           "georeference)\n";
  }
  int index = 0;
  for (const v1::ExportSession& es : response.sessions()) {
    out << "comment session " << index++ << " " << Label(es.session()) << "\n";
  }
  out << "element vertex " << vertices
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float diameter_m\n"
         "property int session\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
         "end_header\n";
  index = 0;
  for (const v1::ExportSession& es : response.sessions()) {
    const std::optional<geometry::Georeference> frame = FrameOf(es.session());
    const auto& colour = kPalette[index % kPalette.size()];
    for (const v1::Fruit& f : es.fruits()) {
      Eigen::Vector3d p = Position(f);
      if (all_georeferenced && common) {
        p = common->ToEnu(frame->ToGeodetic(p));
      }
      char line[160];
      std::snprintf(line, sizeof(line), "%.4f %.4f %.4f %.4f %d %d %d %d\n", p.x(), p.y(), p.z(),
                    f.diameter_m(), index, colour[0], colour[1], colour[2]);
      out << line;
    }
    ++index;
  }
}

}  // namespace orchard::cli
