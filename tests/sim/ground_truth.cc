#include "ground_truth.h"

#include <cstdio>

#include "gps_model.h"

namespace orchard::sim {
namespace {

std::string Fixed(double value, int digits = 6) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  std::string s = buffer;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string Vector(const Eigen::Vector3d& v) {
  return "[" + Fixed(v.x()) + ", " + Fixed(v.y()) + ", " + Fixed(v.z()) + "]";
}

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

}  // namespace

std::string GroundTruthJson(const std::string& scenario, uint64_t seed, const SimKnobs& knobs,
                            const OrchardModel& model, const std::vector<SessionTruth>& sessions) {
  std::string out = "{\n  \"scenario\": " + Quoted(scenario) +
                    ",\n  \"seed\": " + std::to_string(seed) + ",\n  \"knobs\": {";
  bool first = true;
  for (const KnobInfo& knob : KnobTable()) {
    char buffer[128];
    std::snprintf(buffer, sizeof(buffer), "%s\n    \"%s\": %.6g", first ? "" : ",", knob.name,
                  knobs.*knob.field);
    out += buffer;
    first = false;
  }
  out +=
      "\n  },\n  \"frames\": {\"world\": \"x along the rows, y across, z up; metres\", "
      "\"odom\": \"camera_init of /Odometry\"},\n  \"trees\": [";
  for (size_t i = 0; i < model.trees.size(); ++i) {
    const TreeSpec& tree = model.trees[i];
    out += (i ? ",\n    " : "\n    ");
    out += "{\"id\": " + Quoted(tree.id) + ", \"row\": " + Quoted(tree.row) +
           ", \"position\": " + Vector(tree.base) + "}";
  }
  out += "\n  ],\n  \"sessions\": [";
  for (size_t s = 0; s < sessions.size(); ++s) {
    const SessionTruth& session = sessions[s];
    out += (s ? ",\n    {" : "\n    {");
    out += "\n      \"index\": " + std::to_string(session.index) +
           ",\n      \"date\": " + Quoted(session.date) + ",\n      \"bags\": [";
    for (size_t b = 0; b < session.bags.size(); ++b) {
      out += (b ? ", " : "") + Quoted(session.bags[b]);
    }
    out += "],\n      \"world_from_odom\": [";
    const Eigen::Matrix4d m = session.world_from_odom.matrix();
    for (int r = 0; r < 4; ++r) {
      out += r ? ", [" : "[";
      for (int c = 0; c < 4; ++c) out += (c ? ", " : "") + Fixed(m(r, c), 9);
      out += "]";
    }
    out += "],\n      \"duration_s\": " + Fixed(session.duration_s, 3) +
           ",\n      \"distance_m\": " + Fixed(session.distance_m, 3) + ",\n      \"fruits\": [";
    for (size_t f = 0; f < session.fruits.size(); ++f) {
      const FruitTruth& truth = session.fruits[f];
      const FruitSpec& spec = model.fruits[truth.fruit];
      out += (f ? ",\n        " : "\n        ");
      out += "{\"id\": " + Quoted(spec.id) + ", \"tree\": " + Quoted(model.trees[spec.tree].id) +
             ", \"position\": " + Vector(truth.position) +
             ", \"diameter_m\": " + Fixed(truth.diameter_m) +
             ", \"observable\": " + (truth.observable ? "true" : "false") +
             ", \"frames_visible\": " + std::to_string(truth.frames_visible) +
             ", \"frames_detectable\": " + std::to_string(truth.frames_detectable) +
             ", \"best_visible_fraction\": " + Fixed(truth.best_visible_fraction, 3) +
             ", \"red_fraction\": " + Fixed(truth.red, 3) +
             ", \"cluster\": " + std::to_string(spec.cluster) +
             ", \"interior\": " + (spec.interior ? "true" : "false") + "}";
    }
    out += session.fruits.empty() ? "]\n    }" : "\n      ]\n    }";
  }
  out += "\n  ]\n}\n";
  return out;
}

std::string TreesCsv(const OrchardModel& model, const geometry::Pose& world_from_odom0) {
  std::string out = "tree_id,row,x,y,z\n";
  const geometry::Pose odom_from_world = world_from_odom0.inverse();
  for (const TreeSpec& tree : model.trees) {
    const Eigen::Vector3d p = odom_from_world * tree.base;
    out += tree.id + "," + tree.row + "," + Fixed(p.x(), 4) + "," + Fixed(p.y(), 4) + "," +
           Fixed(p.z(), 4) + "\n";
  }
  return out;
}

std::string TreesLatLonCsv(const OrchardModel& model, const SimKnobs& knobs) {
  std::string out = "tree_id,row,lat,lon\n";
  for (const TreeSpec& tree : model.trees) {
    const geometry::Geodetic g = WorldToGeodetic(knobs, tree.base);
    out += tree.id + "," + tree.row + "," + Fixed(g.lat_deg, 9) + "," + Fixed(g.lon_deg, 9) + "\n";
  }
  return out;
}

}  // namespace orchard::sim
