#pragma once

#include <algorithm>
#include <vector>

namespace orchard {

// The upper median (the element at size / 2 in sorted order); 0 for no values.
inline double UpperMedian(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace orchard
