#pragma once

// Tree batches of the paper's count metric: consecutive trees in id order, in groups.

#include <string>
#include <vector>

namespace orchard::metrics {

// Natural order of ids: runs of digits compare as numbers ("T2" < "T10"), the rest as text;
// on a numeric tie the shorter run (fewer leading zeros) comes first.
bool NaturalLess(const std::string& a, const std::string& b);

// The distinct `tree_ids` in natural order, cut into groups of `batch_size` (>= 1); the last
// group holds the remainder (10 trees in groups of 3: 3, 3, 3, 1).
std::vector<std::vector<std::string>> MakeTreeBatches(std::vector<std::string> tree_ids,
                                                      int batch_size);

}  // namespace orchard::metrics
