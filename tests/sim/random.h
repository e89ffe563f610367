#pragma once

#include <cstdint>
#include <random>

namespace orchard::sim {

// Seeded generator with its own distributions: std:: distributions differ between standard
// library versions, these do not, so a seed gives the same world everywhere.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  uint64_t Next() { return engine_(); }
  double Uniform();  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int UniformInt(int lo, int hi);  // inclusive
  double Normal(double mean = 0.0, double sigma = 1.0);
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  std::mt19937_64 engine_;
};

// Stateless noise for work done in parallel: a value depends only on its key.
uint64_t HashKey(uint64_t a, uint64_t b = 0, uint64_t c = 0, uint64_t d = 0);
double HashUniform(uint64_t key);  // [0, 1)
double HashNormal(uint64_t key);
// Approximately normal (sum of four uniforms), cheaper: for image noise.
double HashNormalFast(uint64_t key);

}  // namespace orchard::sim
