#pragma once

// Structure-of-arrays point sets in the map frame, with per-point times.

#include <cstddef>
#include <vector>

namespace orchard::fusion {

// Non-owning view of SoA points; `t` is seconds after `time_origin_s` (may be null when times
// are not needed).
struct PointCloudView {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* z = nullptr;
  const float* t = nullptr;
  size_t size = 0;
  double time_origin_s = 0.0;
};

// Owning SoA points: map frame, times as seconds after `time_origin_s`.
struct PointCloud {
  double time_origin_s = 0.0;
  std::vector<float> x;
  std::vector<float> y;
  std::vector<float> z;
  std::vector<float> t;

  size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  void clear() {
    x.clear();
    y.clear();
    z.clear();
    t.clear();
  }
  void reserve(size_t n) {
    x.reserve(n);
    y.reserve(n);
    z.reserve(n);
    t.reserve(n);
  }
  void resize(size_t n) {
    x.resize(n);
    y.resize(n);
    z.resize(n);
    t.resize(n);
  }
  PointCloudView view() const {
    return {x.data(), y.data(), z.data(), t.data(), x.size(), time_origin_s};
  }
};

}  // namespace orchard::fusion
