#include "metrics/evaluate.h"

#include <algorithm>
#include <map>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "metrics/identity_resolution.h"
#include "metrics/matched_errors.h"

namespace orchard::metrics {
namespace {

std::optional<double> MeanOfExisting(const std::vector<std::optional<double>>& values) {
  double sum = 0.0;
  int n = 0;
  for (const std::optional<double>& v : values) {
    if (!v) continue;
    sum += *v;
    ++n;
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

// Ground-truth sessions in order (index, then date), each with its estimated session or -1.
absl::StatusOr<std::vector<std::pair<int, int>>> PairSessionsByDate(const GroundTruth& truth,
                                                                    const EstimatedMap& estimate) {
  std::map<std::string, int> truth_of_date, estimate_of_date;
  for (int t = 0; t < static_cast<int>(truth.sessions.size()); ++t) {
    const TruthSession& s = truth.sessions[t];
    if (!truth_of_date.emplace(s.date, t).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("ground truth has two sessions dated ", s.date));
    }
  }
  for (int e = 0; e < static_cast<int>(estimate.sessions.size()); ++e) {
    const EstimatedSession& s = estimate.sessions[e];
    const auto [it, inserted] = estimate_of_date.emplace(s.date, e);
    if (!inserted) {
      return absl::InvalidArgumentError(absl::StrCat("export has two sessions dated ", s.date, ": ",
                                                     estimate.sessions[it->second].id, " and ",
                                                     s.id));
    }
    if (truth_of_date.count(s.date) == 0) {
      return absl::InvalidArgumentError(absl::StrCat("export session ", s.id, " (", s.date,
                                                     ") has no ground-truth session of that date"));
    }
  }
  std::vector<std::pair<int, int>> order;
  for (int t = 0; t < static_cast<int>(truth.sessions.size()); ++t) {
    const auto it = estimate_of_date.find(truth.sessions[t].date);
    order.emplace_back(t, it == estimate_of_date.end() ? -1 : it->second);
  }
  std::sort(order.begin(), order.end(), [&truth](const auto& x, const auto& y) {
    const TruthSession& a = truth.sessions[x.first];
    const TruthSession& b = truth.sessions[y.first];
    return a.index != b.index ? a.index < b.index : a.date < b.date;
  });
  return order;
}

}  // namespace

absl::Status EvalOptions::Validate() const {
  if (absl::Status s = match.Validate(); !s.ok()) return s;
  return count.Validate();
}

absl::StatusOr<EvalReport> Evaluate(const GroundTruth& truth, const EstimatedMap& estimate,
                                    const EvalOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  absl::StatusOr<std::vector<std::pair<int, int>>> order = PairSessionsByDate(truth, estimate);
  if (!order.ok()) return order.status();
  absl::StatusOr<std::vector<std::vector<std::string>>> identities = ResolveIdentities(estimate);
  if (!identities.ok()) return identities.status();

  EvalReport report;
  report.options = options;
  std::vector<TreeBatch> all_batches;
  std::vector<double> all_sizes, all_positions;
  int all_estimated = 0, all_observable = 0;
  // Per evaluated session, in order: each estimate's identity and matched true fruit.
  std::vector<std::vector<FruitLinkLabel>> labelled;

  for (const auto& [t, e] : *order) {
    const TruthSession& ts = truth.sessions[t];
    if (e < 0) {
      report.notes.push_back(absl::StrCat("ground-truth session ", ts.index, " (", ts.date,
                                          ") is not in the export: not evaluated"));
      continue;
    }
    const EstimatedSession& es = estimate.sessions[e];
    absl::StatusOr<SessionMatch> match = MatchSession(ts, es, options.match);
    if (!match.ok()) return match.status();

    SessionEval se;
    se.truth_index = ts.index;
    se.date = ts.date;
    se.session = es.id;
    se.estimated = static_cast<int>(es.fruits.size());
    se.truth_fruits = static_cast<int>(ts.fruits.size());
    se.truth_observable = static_cast<int>(std::count_if(
        ts.fruits.begin(), ts.fruits.end(), [](const TruthFruit& f) { return f.observable; }));
    se.counts = CountSession(truth.trees, ts, es, match->world_positions, options.count);
    se.batches = SummarizeBatches(se.counts.batches);
    se.matched = match->matched;
    for (int i : match->truth_of_estimate) {
      if (i >= 0 && ts.fruits[i].observable) ++se.matched_observable;
    }
    se.alignment_refined = match->refined;
    se.alignment_rounds = match->alignment_rounds;
    se.alignment_pairs = match->alignment_pairs;
    se.alignment_rotation_deg = match->correction_rotation_deg;
    se.alignment_mean_shift_m = match->correction_mean_shift_m;
    se.matched_without_refinement = match->matched_without_refinement;
    const SizeErrors sizes = DiameterErrors(ts, es, *match);
    se.size_abs_error_cm = Summarize(sizes.abs_error_cm);
    se.matched_without_diameter = sizes.matched_without_diameter;
    const std::vector<double> positions = PositionErrors(ts, *match);
    se.position_error_m = Summarize(positions);

    all_batches.insert(all_batches.end(), se.counts.batches.begin(), se.counts.batches.end());
    all_sizes.insert(all_sizes.end(), sizes.abs_error_cm.begin(), sizes.abs_error_cm.end());
    all_positions.insert(all_positions.end(), positions.begin(), positions.end());
    all_estimated += se.counts.total.estimated;
    all_observable += se.counts.total.truth;

    std::vector<FruitLinkLabel> labels(es.fruits.size());
    for (size_t i = 0; i < es.fruits.size(); ++i) {
      labels[i].identity = (*identities)[e][i];
      const int j = match->truth_of_estimate[i];
      if (j >= 0) labels[i].truth = ts.fruits[j].id;
    }
    labelled.push_back(std::move(labels));
    report.sessions.push_back(std::move(se));
  }

  report.count = MakeCountError(all_estimated, all_observable);
  report.batches = SummarizeBatches(all_batches);
  report.size_abs_error_cm = Summarize(all_sizes);
  report.position_error_m = Summarize(all_positions);

  std::vector<std::optional<double>> precisions, recalls, f1s;
  for (size_t k = 0; k + 1 < labelled.size(); ++k) {
    SessionPairEval pair;
    const SessionEval& from = report.sessions[k];
    const SessionEval& to = report.sessions[k + 1];
    pair.from_session = from.session;
    pair.to_session = to.session;
    pair.from_date = from.date;
    pair.to_date = to.date;
    pair.score = ScoreAssociation(labelled[k], labelled[k + 1]);
    precisions.push_back(pair.score.precision);
    recalls.push_back(pair.score.recall);
    f1s.push_back(pair.score.f1);
    report.pairs.push_back(std::move(pair));
  }
  report.mean_precision = MeanOfExisting(precisions);
  report.mean_recall = MeanOfExisting(recalls);
  report.mean_f1 = MeanOfExisting(f1s);
  return report;
}

}  // namespace orchard::metrics
