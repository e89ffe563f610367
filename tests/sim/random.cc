#include "random.h"

#include <cmath>

namespace orchard::sim {
namespace {

uint64_t SplitMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double ToUnit(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace

double Rng::Uniform() { return ToUnit(engine_()); }

int Rng::UniformInt(int lo, int hi) {
  const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
  return lo + static_cast<int>(engine_() % span);
}

double Rng::Normal(double mean, double sigma) {
  const double u1 = 1.0 - Uniform();
  const double u2 = Uniform();
  return mean + sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

uint64_t HashKey(uint64_t a, uint64_t b, uint64_t c, uint64_t d) {
  return SplitMix(SplitMix(SplitMix(SplitMix(a) ^ b) ^ c) ^ d);
}

double HashUniform(uint64_t key) { return ToUnit(SplitMix(key)); }

double HashNormal(uint64_t key) {
  const double u1 = 1.0 - HashUniform(key);
  const double u2 = HashUniform(key ^ 0x5bd1e9955bd1e995ULL);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

double HashNormalFast(uint64_t key) {
  const uint64_t bits = SplitMix(key);
  const double sum = static_cast<double>(bits & 0xffff) +
                     static_cast<double>((bits >> 16) & 0xffff) +
                     static_cast<double>((bits >> 32) & 0xffff) + static_cast<double>(bits >> 48);
  return (sum / 65536.0 - 2.0) * 1.7320508075688772;
}

}  // namespace orchard::sim
