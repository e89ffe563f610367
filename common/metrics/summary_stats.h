#pragma once

#include <vector>

namespace orchard::metrics {

// Count, mean, population standard deviation (divides by n), median, min and max of a sample.
// All zero when the sample is empty (count == 0 says the statistics are undefined).
struct SummaryStats {
  int count = 0;
  double mean = 0.0;
  double std = 0.0;
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};

SummaryStats Summarize(std::vector<double> values);

}  // namespace orchard::metrics
