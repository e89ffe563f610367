#include "metrics/tree_batches.h"

#include <algorithm>
#include <cctype>

namespace orchard::metrics {
namespace {

bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

}  // namespace

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (IsDigit(a[i]) && IsDigit(b[j])) {
      size_t ie = i, je = j;
      while (ie < a.size() && IsDigit(a[ie])) ++ie;
      while (je < b.size() && IsDigit(b[je])) ++je;
      size_t is = i, js = j;  // skip leading zeros
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      const size_t la = ie - is, lb = je - js;
      if (la != lb) return la < lb;
      const int c = a.compare(is, la, b, js, lb);
      if (c != 0) return c < 0;
      if (ie - i != je - j) return ie - i < je - j;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::vector<std::vector<std::string>> MakeTreeBatches(std::vector<std::string> tree_ids,
                                                      int batch_size) {
  std::sort(tree_ids.begin(), tree_ids.end(), NaturalLess);
  tree_ids.erase(std::unique(tree_ids.begin(), tree_ids.end()), tree_ids.end());
  std::vector<std::vector<std::string>> batches;
  if (batch_size < 1) return batches;
  for (size_t i = 0; i < tree_ids.size(); i += batch_size) {
    const size_t end = std::min(tree_ids.size(), i + static_cast<size_t>(batch_size));
    batches.emplace_back(tree_ids.begin() + i, tree_ids.begin() + end);
  }
  return batches;
}

}  // namespace orchard::metrics
