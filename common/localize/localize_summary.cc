#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "localize/localizer.h"

namespace orchard::localize {

std::string LocalizeSummary::BriefReport() const {
  int64_t skipped = 0;
  for (const auto& [reason, n] : frames_skipped) skipped += n;
  return absl::StrFormat(
      "frames %d/%d (skipped %d), scans %d/%d, detections %d (%d with points), tracks %d "
      "(pairs refused %d), "
      "merged by re-id %d, fragments joined %d (refused %d), dropped by count rule %d (isolated "
      "counted %d), "
      "never seen well %d, merged by sphere overlap %d (one sphere %d), fruits %d (sized %d, with "
      "tree %d), "
      "trees: %s, refinement: %s, median mask %.1f px (%.1f cm)%s, walk %.2f m/s, detector "
      "misses ~%.0f %% of frames (%d steps)%s",
      frames_processed, frames_received, skipped, scans_used, scans_received, detections,
      detections_with_points, tracks, tracker_pairs_refused_lateral, tracks_merged_by_reid,
      tracks_merged_by_fragment, fragment_merges_refused_lateral, tracks_dropped_by_count_rule,
      tracks_counted_isolated, tracks_dropped_by_visibility, tracks_merged_by_sphere,
      tracks_merged_by_one_sphere, fruits, fruits_sized, fruits_with_tree,
      tree_source.empty() ? "none" : tree_source, refinement_converged ? "usable" : "not used",
      median_mask_px, 100.0 * median_apparent_diameter_m,
      small_fruit_rules ? " (small-fruit rules)" : "", walk_speed_mps, 100.0 * estimated_miss_rate,
      miss_rate_steps,
      missed_frames_filled  ? " (missed frames filled)"
      : more_visible_frames ? " (one more well-seen mask asked)"
                            : "");
}

}  // namespace orchard::localize
