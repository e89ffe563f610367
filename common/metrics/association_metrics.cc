#include "metrics/association_metrics.h"

#include <map>

namespace orchard::metrics {

AssociationScore ScoreAssociation(const std::vector<FruitLinkLabel>& a,
                                  const std::vector<FruitLinkLabel>& b) {
  AssociationScore score;
  std::map<std::string, int> b_of_identity, b_of_truth;
  for (int j = 0; j < static_cast<int>(b.size()); ++j) {
    if (!b[j].identity.empty()) b_of_identity.emplace(b[j].identity, j);
    if (!b[j].truth.empty()) b_of_truth.emplace(b[j].truth, j);
  }
  for (const FruitLinkLabel& fa : a) {
    if (!fa.identity.empty()) {
      const auto link = b_of_identity.find(fa.identity);
      if (link != b_of_identity.end()) {
        ++score.predicted_links;
        const FruitLinkLabel& fb = b[link->second];
        if (!fa.truth.empty() && fa.truth == fb.truth) {
          ++score.tp;
        } else {
          ++score.fp;
        }
      }
    }
    if (fa.truth.empty()) continue;
    const auto same = b_of_truth.find(fa.truth);
    if (same == b_of_truth.end()) continue;
    ++score.true_links;
    const FruitLinkLabel& fb = b[same->second];
    if (fa.identity.empty() || fa.identity != fb.identity) ++score.fn;
  }
  if (score.tp + score.fp > 0)
    score.precision = static_cast<double>(score.tp) / (score.tp + score.fp);
  if (score.tp + score.fn > 0) score.recall = static_cast<double>(score.tp) / (score.tp + score.fn);
  const int f1_denominator = 2 * score.tp + score.fp + score.fn;
  if (f1_denominator > 0) score.f1 = 2.0 * score.tp / f1_denominator;
  return score;
}

}  // namespace orchard::metrics
