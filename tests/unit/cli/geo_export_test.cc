#include "client/cli/geo_export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "geometry/geodetic.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

constexpr double kLat = 40.157, kLon = -76.307, kAlt = 110.0;

// A session whose map is yawed 90 deg (map x = north) and shifted 10 m east of the origin.
void AddSession(v1::ExportResponse& r, const std::string& id, bool georeferenced,
                const std::vector<std::array<double, 3>>& fruits) {
  v1::ExportSession* s = r.add_sessions();
  s->mutable_session()->set_id(id);
  s->mutable_session()->set_date("2024-06-12");
  if (georeferenced) {
    v1::Georeference* g = s->mutable_session()->mutable_georeference();
    g->set_origin_lat(kLat);
    g->set_origin_lon(kLon);
    g->set_origin_alt_m(kAlt);
    g->set_yaw_rad(M_PI / 2);
    g->set_east_m(10.0);
  }
  int n = 0;
  for (const auto& p : fruits) {
    v1::Fruit* f = s->add_fruits();
    f->set_id(id + "F" + std::to_string(n++));
    for (double v : p) f->add_position(v);
    f->set_diameter_m(0.07);
    f->set_tree("T01");
  }
}

TEST(GeoExportTest, GeoJsonPutsFruitsAtTheirLonLat) {
  v1::ExportResponse r;
  r.set_orchard("grove");
  AddSession(r, "S1", true, {{{5.0, 0.0, 1.0}}, {{0.0, 2.0, 1.5}}});
  absl::StatusOr<GeoJsonExport> geo = ExportToGeoJson(r);
  ASSERT_TRUE(geo.ok()) << geo.status();
  const auto& doc = geo->document;
  EXPECT_EQ(doc["type"], "FeatureCollection");
  ASSERT_EQ(doc["features"].size(), 2u);
  const geometry::LocalTangentPlane plane({kLat, kLon, kAlt});
  // Map (5, 0) is 5 m north of the shifted origin: ENU (10, 5); map (0, 2) is 2 m west: (8, 0).
  const std::vector<Eigen::Vector3d> expected = {{10.0, 5.0, 1.0}, {8.0, 0.0, 1.5}};
  for (size_t i = 0; i < 2; ++i) {
    const auto& f = doc["features"][i];
    EXPECT_EQ(f["type"], "Feature");
    EXPECT_EQ(f["geometry"]["type"], "Point");
    const auto& c = f["geometry"]["coordinates"];
    const Eigen::Vector3d enu =
        plane.ToEnu({c[1].get<double>(), c[0].get<double>(), c[2].get<double>()});
    EXPECT_LT((enu - expected[i]).norm(), 1e-6) << enu.transpose();
    EXPECT_EQ(f["properties"]["session"], "S1");
    EXPECT_EQ(f["properties"]["tree"], "T01");
  }
  EXPECT_TRUE(geo->skipped.empty());
}

TEST(GeoExportTest, SessionsWithoutGpsAreSkippedOrRefused) {
  v1::ExportResponse r;
  r.set_orchard("grove");
  AddSession(r, "S1", true, {{{1.0, 0.0, 0.0}}});
  AddSession(r, "S2", false, {{{1.0, 0.0, 0.0}}});
  absl::StatusOr<GeoJsonExport> geo = ExportToGeoJson(r);
  ASSERT_TRUE(geo.ok());
  EXPECT_EQ(geo->document["features"].size(), 1u);
  EXPECT_EQ(geo->skipped, (std::vector<std::string>{"S2 2024-06-12"}));

  v1::ExportResponse none;
  none.set_orchard("grove");
  AddSession(none, "S2", false, {{{1.0, 0.0, 0.0}}});
  absl::StatusOr<GeoJsonExport> refused = ExportToGeoJson(none);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("no session of grove"), std::string::npos);
}

std::vector<std::string> Lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(GeoExportTest, PlyIsInOneEnuFrameWhenEverySessionIsGeoreferenced) {
  v1::ExportResponse r;
  r.set_orchard("grove");
  AddSession(r, "S1", true, {{{5.0, 0.0, 1.0}}});
  AddSession(r, "S2", true, {{{0.0, 2.0, 1.5}}, {{1.0, 1.0, 1.0}}});
  std::ostringstream out;
  WriteExportPly(r, out);
  const std::vector<std::string> lines = Lines(out.str());
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0], "ply");
  EXPECT_EQ(lines[1], "format ascii 1.0");
  int header_end = -1;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] == "end_header") header_end = static_cast<int>(i);
  }
  ASSERT_GT(header_end, 0);
  EXPECT_NE(out.str().find("element vertex 3\n"), std::string::npos);
  EXPECT_NE(out.str().find("comment frame east-north-up"), std::string::npos);
  ASSERT_EQ(lines.size(), static_cast<size_t>(header_end) + 4);
  double x, y, z, d;
  int session, red, green, blue;
  ASSERT_EQ(std::sscanf(lines[header_end + 1].c_str(), "%lf %lf %lf %lf %d %d %d %d", &x, &y, &z,
                        &d, &session, &red, &green, &blue),
            8);
  EXPECT_NEAR(x, 10.0, 1e-3);
  EXPECT_NEAR(y, 5.0, 1e-3);
  EXPECT_NEAR(z, 1.0, 1e-3);
  EXPECT_EQ(session, 0);
  ASSERT_EQ(
      std::sscanf(lines[header_end + 2].c_str(), "%lf %lf %lf %lf %d", &x, &y, &z, &d, &session),
      5);
  EXPECT_NEAR(x, 8.0, 1e-3);
  EXPECT_NEAR(y, 0.0, 1e-3);
  EXPECT_EQ(session, 1);
}

TEST(GeoExportTest, PlyFallsBackToMapFramesAndSaysSo) {
  v1::ExportResponse r;
  r.set_orchard("grove");
  AddSession(r, "S1", true, {{{5.0, 0.0, 1.0}}});
  AddSession(r, "S2", false, {{{0.0, 2.0, 1.5}}});
  std::ostringstream out;
  WriteExportPly(r, out);
  EXPECT_NE(out.str().find("comment frame each session's own map frame"), std::string::npos);
  EXPECT_NE(out.str().find("\n5.0000 0.0000 1.0000 0.0700 0 "), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("\n0.0000 2.0000 1.5000 0.0700 1 "), std::string::npos);
}

}  // namespace
}  // namespace orchard::cli
