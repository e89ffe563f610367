#include "orchard_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "random.h"
#include "scenario.h"

namespace orchard::sim {
namespace {

std::string NumberedId(char prefix, int number, int width) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%c%0*d", prefix, width, number);
  return buffer;
}

Eigen::Vector3d RandomUnit(Rng& rng) {
  const double z = rng.Uniform(-1.0, 1.0);
  const double phi = rng.Uniform(0.0, 2.0 * M_PI);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Eigen::Vector3d CanopyPoint(const SimKnobs& knobs, const TreeSpec& tree, double z, double rho,
                            double theta) {
  const double r = rho * tree.canopy_radius_m * CanopyProfile(knobs, z);
  return tree.base + Eigen::Vector3d(r * std::cos(theta), 0.75 * r * std::sin(theta), z);
}

void AddTreeWood(const SimKnobs& knobs, const TreeSpec& tree, Rng& rng, OrchardModel& model) {
  const double top = knobs.canopy_top_m - 0.15;
  const Eigen::Vector3d mid =
      tree.base + Eigen::Vector3d(rng.Normal(0, 0.02), rng.Normal(0, 0.02), 1.2);
  model.cylinders.push_back({tree.base, mid, 0.05, Material::kWood});
  model.cylinders.push_back(
      {mid, tree.base + Eigen::Vector3d(rng.Normal(0, 0.03), rng.Normal(0, 0.03), top), 0.03,
       Material::kWood});
  const int branches = 8;
  for (int i = 0; i < branches; ++i) {
    const double z = knobs.canopy_base_m + 0.15 +
                     (top - knobs.canopy_base_m - 0.4) * (i + rng.Uniform()) / branches;
    const double theta = rng.Uniform(0, 2 * M_PI);
    const double length = rng.Uniform(0.5, 0.85) * tree.canopy_radius_m * CanopyProfile(knobs, z);
    const double rise = rng.Uniform(0.1, 0.5);
    const Eigen::Vector3d start = tree.base + Eigen::Vector3d(0, 0, z);
    const Eigen::Vector3d dir =
        Eigen::Vector3d(std::cos(theta), 0.75 * std::sin(theta), rise).normalized();
    model.cylinders.push_back(
        {start, start + length * dir, rng.Uniform(0.01, 0.018), Material::kWood});
  }
}

void AddLeaves(const SimKnobs& knobs, const TreeSpec& tree, Rng& rng, OrchardModel& model) {
  static const Eigen::Vector3f kGreens[] = {{0.10f, 0.26f, 0.05f},
                                            {0.16f, 0.33f, 0.07f},
                                            {0.07f, 0.19f, 0.04f},
                                            {0.21f, 0.36f, 0.09f},
                                            {0.12f, 0.30f, 0.10f}};
  const int count = static_cast<int>(knobs.leaves_per_tree);
  for (int i = 0; i < count; ++i) {
    double z = 0.0;
    do {
      z = rng.Uniform(knobs.canopy_base_m, knobs.canopy_top_m);
    } while (rng.Uniform() > CanopyProfile(knobs, z));
    const double rho = std::pow(rng.Uniform(), 0.35);
    LeafSpec leaf;
    leaf.center = CanopyPoint(knobs, tree, z, std::min(1.05, rho), rng.Uniform(0, 2 * M_PI));
    leaf.normal = (RandomUnit(rng) + Eigen::Vector3d(0, 0, 0.7)).normalized();
    leaf.radius_m = knobs.leaf_radius_m * rng.Uniform(0.7, 1.25);
    leaf.density_rank = rng.Uniform();
    const Eigen::Vector3f base = kGreens[rng.UniformInt(0, 4)];
    leaf.color = (base * static_cast<float>(rng.Uniform(0.8, 1.2))).cwiseMin(1.0f);
    model.leaves.push_back(leaf);
  }
}

double FinalDiameter(const SimKnobs& knobs, Rng& rng) {
  return std::max(0.03, rng.Normal(knobs.growth_final_diameter_m, knobs.growth_final_sigma_m));
}

FruitSpec NewFruit(const SimKnobs& knobs, int tree, Rng& rng) {
  FruitSpec fruit;
  fruit.tree = tree;
  fruit.final_diameter_m = FinalDiameter(knobs, rng);
  fruit.growth_midpoint_doy =
      rng.Normal(knobs.growth_midpoint_doy, knobs.growth_midpoint_sigma_days);
  fruit.color_change_doy = rng.Normal(knobs.color_change_doy, knobs.color_change_sigma_days);
  fruit.red_max = rng.Uniform(0.55, 1.0);
  fruit.hue_shift = rng.Uniform(-1.0, 1.0);
  fruit.blush_direction = RandomUnit(rng);
  fruit.sag_max_m = rng.Uniform(0.2, 1.0) * knobs.sag_max_m;
  fruit.motion_key = rng.Next();
  return fruit;
}

bool Overlaps(const std::vector<FruitSpec>& fruits, size_t from, const FruitSpec& f) {
  for (size_t i = from; i < fruits.size(); ++i) {
    const double min_gap = 0.5 * (fruits[i].final_diameter_m + f.final_diameter_m) - 1e-4;
    if ((fruits[i].anchor - f.anchor).norm() < min_gap) return true;
  }
  return false;
}

// Fruits of one tree: single fruits and touching clusters of 2-4, near the canopy surface
// or (interior_fraction) deep inside it.
void AddFruits(const SimKnobs& knobs, int tree_index, const TreeSpec& tree, int born, int count,
               Rng& rng, int& next_cluster, OrchardModel& model) {
  const size_t first = model.fruits.size();
  const double cluster_prob = knobs.cluster_fraction / (3.0 - 2.0 * knobs.cluster_fraction);
  const double z_lo = std::max(knobs.fruit_height_min_m, knobs.canopy_base_m + 0.05);
  const double z_hi = std::min(knobs.fruit_height_max_m, knobs.canopy_top_m - 0.2);
  int placed = 0;
  for (int attempt = 0; placed < count && attempt < count * 40; ++attempt) {
    const int size = (born == 0 && rng.Bernoulli(cluster_prob)) ? rng.UniformInt(2, 4) : 1;
    const bool interior = rng.Bernoulli(knobs.interior_fraction);
    FruitSpec seed_fruit = NewFruit(knobs, tree_index, rng);
    const double z = rng.Uniform(z_lo, z_hi);
    const double rho = interior ? rng.Uniform(0.1, 0.45) : rng.Uniform(0.65, 1.02);
    seed_fruit.anchor = CanopyPoint(knobs, tree, z, rho, rng.Uniform(0, 2 * M_PI));
    seed_fruit.interior = interior;
    seed_fruit.born_session = born;
    if (Overlaps(model.fruits, first, seed_fruit)) continue;
    const int cluster = size > 1 ? next_cluster++ : -1;
    seed_fruit.cluster = cluster;
    const size_t cluster_start = model.fruits.size();
    model.fruits.push_back(seed_fruit);
    ++placed;
    for (int member = 1; member < size && placed < count; ++member) {
      for (int retry = 0; retry < 20; ++retry) {
        FruitSpec f = NewFruit(knobs, tree_index, rng);
        const FruitSpec& touch = model.fruits[cluster_start + rng.UniformInt(0, member - 1)];
        Eigen::Vector3d dir = RandomUnit(rng);
        dir.z() = -std::abs(dir.z()) * 0.7;
        f.anchor =
            touch.anchor + 0.5 * (touch.final_diameter_m + f.final_diameter_m) * dir.normalized();
        f.interior = interior;
        f.cluster = cluster;
        f.born_session = born;
        f.motion_key = seed_fruit.motion_key;
        f.sag_max_m = seed_fruit.sag_max_m;
        if (Overlaps(model.fruits, first, f)) continue;
        model.fruits.push_back(f);
        ++placed;
        break;
      }
    }
  }
}

// Drops: fruit by fruit, interval by interval, the rate falling from early to late.
void AssignDrops(const SimKnobs& knobs, Rng& rng, OrchardModel& model) {
  const int sessions = static_cast<int>(model.dates.size());
  for (FruitSpec& fruit : model.fruits) {
    for (int k = std::max(1, fruit.born_session + 1); k < sessions; ++k) {
      const double w = sessions <= 2
                           ? 1.0
                           : knobs.drop_early_factor +
                                 (2.0 - 2.0 * knobs.drop_early_factor) * (k - 1) / (sessions - 2);
      if (rng.Bernoulli(std::clamp(knobs.drop_rate * w, 0.0, 1.0))) {
        fruit.gone_session = k;
        break;
      }
    }
  }
}

void RemoveLeavesInsideFruits(OrchardModel& model) {
  std::vector<LeafSpec> kept;
  kept.reserve(model.leaves.size());
  for (const LeafSpec& leaf : model.leaves) {
    bool inside = false;
    for (const FruitSpec& fruit : model.fruits) {
      const double clear = 0.5 * fruit.final_diameter_m + 0.01 + leaf.radius_m * 0.5;
      if ((leaf.center - fruit.anchor).squaredNorm() < clear * clear) {
        inside = true;
        break;
      }
    }
    if (!inside) kept.push_back(leaf);
  }
  model.leaves = std::move(kept);
}

}  // namespace

double CanopyProfile(const SimKnobs& knobs, double z) {
  const double u = (z - knobs.canopy_base_m) / (knobs.canopy_top_m - knobs.canopy_base_m);
  if (u < 0.0 || u > 1.0) return 0.0;
  return std::min(1.0, 0.4 + 4.0 * u) * (1.0 - 0.75 * u);
}

OrchardModel GenerateOrchard(const SimKnobs& knobs, uint64_t seed) {
  Rng rng(HashKey(seed, 0x0ac4a2d));
  OrchardModel model;
  model.dates = SessionDates(static_cast<int>(knobs.sessions));
  const int rows = static_cast<int>(knobs.rows);
  const int per_row = static_cast<int>(knobs.trees_per_row);
  const int sessions = static_cast<int>(knobs.sessions);
  int next_cluster = 0;
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < per_row; ++i) {
      TreeSpec tree;
      tree.id = NumberedId('T', r * per_row + i + 1, 2);
      tree.row = "R" + std::to_string(r + 1);
      tree.base = Eigen::Vector3d(i * knobs.tree_spacing_m + rng.Normal(0, 0.04),
                                  r * knobs.row_spacing_m + rng.Normal(0, 0.03), 0.0);
      tree.canopy_radius_m = knobs.canopy_radius_m * rng.Uniform(0.85, 1.1);
      model.trees.push_back(tree);
    }
  }
  std::vector<int> initial_counts;
  for (size_t t = 0; t < model.trees.size(); ++t) {
    AddTreeWood(knobs, model.trees[t], rng, model);
    AddLeaves(knobs, model.trees[t], rng, model);
    const int count = std::max(3, static_cast<int>(std::lround(rng.Normal(
                                      knobs.fruits_per_tree_mean, knobs.fruits_per_tree_sigma))));
    initial_counts.push_back(count);
    AddFruits(knobs, static_cast<int>(t), model.trees[t], 0, count, rng, next_cluster, model);
  }
  for (int k = 1; k < sessions; ++k) {
    for (size_t t = 0; t < model.trees.size(); ++t) {
      int late = 0;
      for (int i = 0; i < initial_counts[t]; ++i) late += rng.Bernoulli(knobs.appear_rate);
      AddFruits(knobs, static_cast<int>(t), model.trees[t], k, late, rng, next_cluster, model);
    }
  }
  AssignDrops(knobs, rng, model);
  RemoveLeavesInsideFruits(model);
  for (size_t i = 0; i < model.fruits.size(); ++i) {
    model.fruits[i].id = NumberedId('F', static_cast<int>(i + 1), 5);
  }
  if (knobs.post_every_trees > 0) {
    const int every = static_cast<int>(knobs.post_every_trees);
    for (int r = 0; r < rows; ++r) {
      const double y = r * knobs.row_spacing_m;
      std::vector<double> xs;
      for (int i = 0; i <= per_row; i += every) xs.push_back((i - 0.5) * knobs.tree_spacing_m);
      if (xs.back() < (per_row - 0.5) * knobs.tree_spacing_m - 1e-9) {
        xs.push_back((per_row - 0.5) * knobs.tree_spacing_m);
      }
      for (const double x : xs) {
        model.cylinders.push_back({{x, y, 0.0}, {x, y, 3.0}, 0.05, Material::kPost});
      }
      if (knobs.wires > 0) {
        for (const double z : {1.0, 1.8, 2.6}) {
          model.cylinders.push_back(
              {{xs.front(), y, z}, {xs.back(), y, z}, 0.003, Material::kWire});
        }
      }
    }
  }
  model.bounds_min = Eigen::Vector3d(-0.5 * knobs.tree_spacing_m - 0.8, -1.0, 0.0);
  model.bounds_max =
      Eigen::Vector3d((per_row - 0.5) * knobs.tree_spacing_m + 0.8,
                      (rows - 1) * knobs.row_spacing_m + 1.0, knobs.canopy_top_m + 0.3);
  return model;
}

}  // namespace orchard::sim
