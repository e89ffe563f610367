#include "session_world.h"

#include <cmath>

#include "random.h"
#include "scenario.h"

namespace orchard::sim {

double FruitDiameter(const SimKnobs& knobs, const FruitSpec& fruit, double day_of_year) {
  const double x = (day_of_year - fruit.growth_midpoint_doy) / knobs.growth_tau_days;
  return knobs.growth_start_diameter_m +
         (fruit.final_diameter_m - knobs.growth_start_diameter_m) / (1.0 + std::exp(-x));
}

double FruitRedness(const SimKnobs& knobs, const FruitSpec& fruit, double day_of_year) {
  const double x = (day_of_year - fruit.color_change_doy) / knobs.color_change_tau_days;
  return fruit.red_max / (1.0 + std::exp(-x));
}

double LeafDensity(const SimKnobs& knobs, int session) {
  const int sessions = static_cast<int>(knobs.sessions);
  if (sessions <= 1) return 1.0;
  return knobs.leaf_density_first +
         (1.0 - knobs.leaf_density_first) * session / static_cast<double>(sessions - 1);
}

SessionWorld BuildSessionWorld(const OrchardModel& model, const SimKnobs& knobs, int session,
                               uint64_t seed) {
  SessionWorld world;
  world.index = session;
  world.date = model.dates[session];
  world.day_of_year = DayOfYear(world.date);
  world.leaf_density = LeafDensity(knobs, session);
  world.fruits.resize(model.fruits.size());
  for (size_t i = 0; i < model.fruits.size(); ++i) {
    const FruitSpec& spec = model.fruits[i];
    FruitState& state = world.fruits[i];
    state.present = session >= spec.born_session && session < spec.gone_session;
    state.diameter_m = FruitDiameter(knobs, spec, world.day_of_year);
    state.red = FruitRedness(knobs, spec, world.day_of_year);
    const double mass_ratio = std::pow(state.diameter_m / spec.final_diameter_m, 3.0);
    const uint64_t key = HashKey(seed, spec.motion_key, static_cast<uint64_t>(session));
    const Eigen::Vector3d jitter(HashNormal(key), HashNormal(key + 1), HashNormal(key + 2));
    state.center = spec.anchor + knobs.jitter_m * jitter * (session > 0 ? 1.0 : 0.0) -
                   Eigen::Vector3d(0, 0, spec.sag_max_m * mass_ratio);
    if (state.present) {
      world.scene.spheres.push_back({state.center, 0.5 * state.diameter_m, static_cast<int>(i)});
    }
  }
  for (size_t i = 0; i < model.leaves.size(); ++i) {
    const LeafSpec& leaf = model.leaves[i];
    if (leaf.density_rank >= world.leaf_density) continue;
    world.scene.discs.push_back({leaf.center, leaf.normal, leaf.radius_m, static_cast<int>(i)});
  }
  for (const CylinderSpec& c : model.cylinders) {
    const Eigen::Vector3d axis = c.b - c.a;
    world.scene.cylinders.push_back({c.a, axis.normalized(), axis.norm(), c.radius_m, c.material});
  }
  return world;
}

}  // namespace orchard::sim
