#include "client/cli/eval_report_format.h"

#include <optional>
#include <string>

#include "client/cli/output.h"

namespace orchard::cli {
namespace {

using metrics::SummaryStats;
using nlohmann::ordered_json;

ordered_json Optional(const std::optional<double>& v) {
  return v ? ordered_json(*v) : ordered_json(nullptr);
}

ordered_json Stat(const SummaryStats& s, double value) {
  return s.count > 0 ? ordered_json(value) : ordered_json(nullptr);
}

ordered_json StatsJson(const SummaryStats& s) {
  return {{"count", s.count},      {"mean", Stat(s, s.mean)},
          {"std", Stat(s, s.std)}, {"median", Stat(s, s.median)},
          {"min", Stat(s, s.min)}, {"max", Stat(s, s.max)}};
}

ordered_json CountJson(const metrics::CountError& c) {
  return {{"estimated", c.estimated},
          {"truth_observable", c.truth},
          {"error", c.error},
          {"abs_error", c.abs_error},
          {"abs_error_percent", Optional(c.abs_error_percent)}};
}

ordered_json BatchSummaryJson(const metrics::BatchSummary& b) {
  return {{"count", b.abs_error.count},
          {"mean_abs_error", Stat(b.abs_error, b.abs_error.mean)},
          {"std_abs_error", Stat(b.abs_error, b.abs_error.std)},
          {"mean_truth_observable", b.mean_truth},
          {"mean_abs_error_percent", Optional(b.mean_abs_error_percent)}};
}

ordered_json SessionJson(const metrics::SessionEval& s) {
  ordered_json batches = ordered_json::array();
  for (const metrics::TreeBatch& b : s.counts.batches) {
    batches.push_back({{"trees", b.trees},
                       {"estimated", b.count.estimated},
                       {"truth_observable", b.count.truth},
                       {"error", b.count.error},
                       {"abs_error", b.count.abs_error}});
  }
  return {
      {"session", s.session},
      {"date", s.date},
      {"truth_index", s.truth_index},
      {"count", CountJson(s.counts.total)},
      {"truth_fruits", s.truth_fruits},
      {"batches", batches},
      {"batch_stats", BatchSummaryJson(s.batches)},
      {"trees_from_position", s.counts.trees_from_position},
      {"estimated_without_tree", s.counts.estimated_without_tree},
      {"matching",
       {{"matched", s.matched},
        {"matched_observable", s.matched_observable},
        {"unmatched_estimated", s.estimated - s.matched},
        {"unmatched_truth_observable", s.truth_observable - s.matched_observable},
        {"matched_without_refinement", s.matched_without_refinement},
        {"alignment",
         {{"refined", s.alignment_refined},
          {"rounds", s.alignment_rounds},
          {"pairs", s.alignment_pairs},
          {"rotation_deg", s.alignment_rotation_deg},
          {"mean_shift_m", s.alignment_mean_shift_m}}}}},
      {"size_abs_error_cm", StatsJson(s.size_abs_error_cm)},
      {"matched_without_diameter", s.matched_without_diameter},
      {"position_error_m", StatsJson(s.position_error_m)},
  };
}

ordered_json PairJson(const metrics::SessionPairEval& p) {
  const metrics::AssociationScore& a = p.score;
  return {{"from", p.from_session},
          {"to", p.to_session},
          {"from_date", p.from_date},
          {"to_date", p.to_date},
          {"predicted_links", a.predicted_links},
          {"true_links", a.true_links},
          {"tp", a.tp},
          {"fp", a.fp},
          {"fn", a.fn},
          {"precision", Optional(a.precision)},
          {"recall", Optional(a.recall)},
          {"f1", Optional(a.f1)}};
}

std::string Fixed(const std::optional<double>& v, int precision, double scale = 1.0) {
  return v ? FormatDouble(*v * scale, precision) : "-";
}

std::string FixedStat(const SummaryStats& s, double value, int precision) {
  return s.count > 0 ? FormatDouble(value, precision) : "-";
}

}  // namespace

ordered_json EvalReportToJson(const metrics::EvalReport& r) {
  const metrics::MatchOptions& m = r.options.match;
  ordered_json sessions = ordered_json::array();
  for (const metrics::SessionEval& s : r.sessions) sessions.push_back(SessionJson(s));
  ordered_json pairs = ordered_json::array();
  for (const metrics::SessionPairEval& p : r.pairs) pairs.push_back(PairJson(p));
  return {{"options",
           {{"gate_m", m.gate_m},
            {"batch_size", r.options.count.batch_size},
            {"refine_alignment", m.refine_alignment},
            {"alignment_gate_m", m.alignment_gate_m},
            {"alignment_iterations", m.alignment_iterations},
            {"min_alignment_pairs", m.min_alignment_pairs},
            {"min_alignment_spread_m", m.min_alignment_spread_m}}},
          {"count", CountJson(r.count)},
          {"batch_stats", BatchSummaryJson(r.batches)},
          {"size_abs_error_cm", StatsJson(r.size_abs_error_cm)},
          {"position_error_m", StatsJson(r.position_error_m)},
          {"association",
           {{"pairs", pairs},
            {"mean_precision", Optional(r.mean_precision)},
            {"mean_recall", Optional(r.mean_recall)},
            {"mean_f1", Optional(r.mean_f1)}}},
          {"sessions", sessions},
          {"notes", r.notes}};
}

void PrintEvalReport(const metrics::EvalReport& r, std::ostream& out) {
  out << "Counts (against observable fruits; batches of " << r.options.count.batch_size
      << " trees)\n";
  Table counts({"SESSION", "DATE", "ESTIMATED", "OBSERVABLE", "ERROR", "ABS %", "BATCHES",
                "BATCH MAE", "BATCH STD", "BATCH MAE %"});
  auto count_row = [](const std::string& name, const std::string& date,
                      const metrics::CountError& c, const metrics::BatchSummary& b) {
    return std::vector<std::string>{name,
                                    date,
                                    std::to_string(c.estimated),
                                    std::to_string(c.truth),
                                    std::to_string(c.error),
                                    Fixed(c.abs_error_percent, 1),
                                    std::to_string(b.abs_error.count),
                                    FixedStat(b.abs_error, b.abs_error.mean, 2),
                                    FixedStat(b.abs_error, b.abs_error.std, 2),
                                    Fixed(b.mean_abs_error_percent, 1)};
  };
  for (const metrics::SessionEval& s : r.sessions) {
    counts.AddRow(count_row(s.session, s.date, s.counts.total, s.batches));
  }
  counts.AddRow(count_row("ALL", "", r.count, r.batches));
  counts.Print(out);

  out << "\nMatched fruits (gate " << FormatDouble(r.options.match.gate_m, 3)
      << " m after rigid alignment)\n";
  Table matched({"SESSION", "MATCHED", "UNMATCHED EST", "MISSED OBS", "SIZE N", "SIZE MAE CM",
                 "SIZE STD CM", "POS MEDIAN M", "POS MEAN M", "ALIGN SHIFT M", "ALIGN ROT DEG"});
  for (const metrics::SessionEval& s : r.sessions) {
    matched.AddRow({s.session, std::to_string(s.matched), std::to_string(s.estimated - s.matched),
                    std::to_string(s.truth_observable - s.matched_observable),
                    std::to_string(s.size_abs_error_cm.count),
                    FixedStat(s.size_abs_error_cm, s.size_abs_error_cm.mean, 2),
                    FixedStat(s.size_abs_error_cm, s.size_abs_error_cm.std, 2),
                    FixedStat(s.position_error_m, s.position_error_m.median, 3),
                    FixedStat(s.position_error_m, s.position_error_m.mean, 3),
                    FormatDouble(s.alignment_mean_shift_m, 3),
                    FormatDouble(s.alignment_rotation_deg, 2)});
  }
  matched.AddRow({"ALL", std::to_string(r.position_error_m.count), "", "",
                  std::to_string(r.size_abs_error_cm.count),
                  FixedStat(r.size_abs_error_cm, r.size_abs_error_cm.mean, 2),
                  FixedStat(r.size_abs_error_cm, r.size_abs_error_cm.std, 2),
                  FixedStat(r.position_error_m, r.position_error_m.median, 3),
                  FixedStat(r.position_error_m, r.position_error_m.mean, 3), "", ""});
  matched.Print(out);

  out << "\n4D association (consecutive session pairs)\n";
  Table pairs({"FROM", "TO", "LINKS", "TRUE LINKS", "TP", "FP", "FN", "PRECISION", "RECALL", "F1"});
  for (const metrics::SessionPairEval& p : r.pairs) {
    const metrics::AssociationScore& a = p.score;
    pairs.AddRow({p.from_session + " " + p.from_date, p.to_session + " " + p.to_date,
                  std::to_string(a.predicted_links), std::to_string(a.true_links),
                  std::to_string(a.tp), std::to_string(a.fp), std::to_string(a.fn),
                  Fixed(a.precision, 3), Fixed(a.recall, 3), Fixed(a.f1, 3)});
  }
  pairs.AddRow({"MEAN", "", "", "", "", "", "", Fixed(r.mean_precision, 3), Fixed(r.mean_recall, 3),
                Fixed(r.mean_f1, 3)});
  pairs.Print(out);
  for (const std::string& note : r.notes) out << "note: " << note << "\n";
}

}  // namespace orchard::cli
