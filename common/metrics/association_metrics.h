#pragma once

// 4D association scores for one pair of consecutive sessions A -> B.
//
// A predicted link is a fruit a of A and a fruit b of B that share an identity. Each estimated
// fruit carries its identity ("" = none) and the id of the true fruit it was matched to
// ("" = unmatched; fruit_matching.h). Then:
//  - TP: a predicted link whose two ends are matched to the same true fruit;
//  - FP: any other predicted link (an end unmatched, or two different true fruits);
//  - FN: a true fruit matched in both sessions whose two estimates are not linked (a fruit with a
//    wrong link is then both an FP and an FN, as in the usual tracking scores);
//  - precision = TP / (TP + FP), recall = TP / (TP + FN), F1 = 2 TP / (2 TP + FP + FN) (their
//    harmonic mean where both exist); each empty when its denominator is 0.
// Identities are assumed to have at most one fruit per session (identity_resolution.h checks it)
// and true ids to be matched at most once per session (the matching is one-to-one).

#include <optional>
#include <string>
#include <vector>

namespace orchard::metrics {

struct FruitLinkLabel {
  std::string identity;  // "" = not associated
  std::string truth;     // "" = not matched to a true fruit
};

struct AssociationScore {
  int predicted_links = 0;
  int true_links = 0;  // true fruits matched in both sessions (= TP + FN)
  int tp = 0;
  int fp = 0;
  int fn = 0;
  std::optional<double> precision;
  std::optional<double> recall;
  std::optional<double> f1;
};

AssociationScore ScoreAssociation(const std::vector<FruitLinkLabel>& a,
                                  const std::vector<FruitLinkLabel>& b);

}  // namespace orchard::metrics
