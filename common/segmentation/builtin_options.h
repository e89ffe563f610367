#pragma once

#include "absl/status/status.h"

namespace orchard::segmentation {

// The weight-free colour/shape segmenter's knobs. Hues are OpenCV's 0-180 scale; saturation and
// value 0-255. Sizes are pixels of the working image (the input scaled by `work_scale`).
struct BuiltinOptions {
  // The input is processed at this scale (1 = full size); masks come back at full size. At 0.5
  // green fruit of 2-3 cm at 1.5 m (radius 3-5 px in a 979 x 819 image) vanished: tuning row
  // 101, 06-12 per-image recall 0.20 at 0.5, 0.62 at 1; job count error -90 % -> -30 %.
  double work_scale = 1.0;

  // Red fruit: hue in [red_hue_low, 180) or [0, red_hue_high], saturation >= red_min_saturation.
  int red_hue_low = 165;
  int red_hue_high = 12;
  int red_min_saturation = 90;

  // Blushed, yellow and yellow-green fruit: hue in (red_hue_high, green_hue_high], which ends
  // on the yellow side of leaf greens, saturation >= green_min_saturation (soil and wood are
  // duller). The upper end moves with the image's own leaf hue (its median green hue) minus
  // `reference_leaf_hue`, so a white-balance change moves fruit and leaves together; the shift
  // is clamped to +-max_hue_shift.
  int green_hue_high = 39;
  int green_min_saturation = 125;
  int reference_leaf_hue = 40;
  int max_hue_shift = 4;
  // Hysteresis: pixels connected to fruit-coloured ones join them when their saturation is at
  // least grow_min_saturation and their hue at most grow_hue_margin past the band (a fruit's
  // shaded and blushed parts are duller than its core).
  int grow_min_saturation = 105;
  int grow_hue_margin = 0;

  // An instance's mean hue (reds counted below 0) may pass the band's upper end by at most this:
  // a leaf whose hue sits just above the band leaves noisy pixels inside it.
  int max_mean_hue_margin = -2;
  // A round, shaded instance (fill >= round_min_fill, sphere evidence >= round_min_shading, see
  // below) is a fruit whatever its colour class says: it may pass the band's upper end by
  // round_mean_hue_margin. Leaves that leak into the band are flat and ragged (median fill 0.58,
  // shading 0.23 against 0.88 and 0.54 for green fruit), so they rarely qualify.
  int round_mean_hue_margin = 0;
  double round_min_fill = 0.75;
  double round_min_shading = 0.4;
  // A part failing the mean-hue limit is retried once on its pixels within the limit (a fruit
  // grown together with leaf pixels at the band's edge).
  bool core_retry = true;

  int min_value = 40;  // darker pixels are no fruit (deep shadow)

  // The fruit-colour mask is opened and closed with a cross of this odd size (work pixels).
  int morph_size = 3;

  // Shape: a fruit is a disc of radius >= min_radius_px; touching fruits are split at the
  // distance-transform peaks (peaks nearer than peak_merge_ratio x the larger radius merge).
  // 2.5 lost May's 1.5-2 cm fruit (tuning season 11 05-24 per-image recall 0.29, 2.0: 0.51).
  double min_radius_px = 2.0;
  // Small discs (radius below fragment_max_radius_px) are pieces of a larger fruit, dropped
  // (0 disables), when
  // - their blob has a disc of at least fragment_size_ratio x fragment_max_radius_px: the blob
  //   is split again without them (a rim or spur of a large fruit),
  // - their centre lies within fragment_reach x R of a disc of radius R >= fragment_size_ratio x
  //   their own (a piece showing between leaves), or
  // - the image has >= 5 candidates whose median radius is >= fragment_image_ratio x their own
  //   (0 disables; the fruit of one image lie at similar depths).
  // Tracked on their own they became duplicates: tuning row 403 (10 Hz, 08-13) +16.9 % -> +7.8 %.
  double fragment_max_radius_px = 2.5;
  double fragment_reach = 3.0;
  double fragment_size_ratio = 1.5;
  double fragment_image_ratio = 2.5;
  // At full scale a fruit behind leaves has peaks about one radius apart: 1.0 split it (tuning
  // row 101 08-13 per-image precision 0.41, job +11.0 %); 1.5 gives 0.56 and +4.8 %.
  double peak_merge_ratio = 1.5;
  // Kept only when area / (pi r^2) of the instance's own peak radius r is at most this (a long
  // thin strip of fruit colour is an edge, not a fruit) and the fill of its bounding circle is
  // at least min_circle_fill.
  double max_area_to_disc = 3.0;
  double min_circle_fill = 0.45;
  // A part failing either test is opened with a disc of this fraction of its own radius (a
  // strip of leaf or shadow in the band, attached to the fruit, is cut off), and the piece
  // holding its centre is tested once more, without the round-fruit hue margin (0 disables).
  // Per image it finds 1-5 % more fruit (seed 11, 0.6), but on tuning row 404 the job read
  // -7.9 / -12.4 / +5.4 / +14.1 % against -8.7 / -12.4 / +1.0 / +8.6 %: the extra parts of
  // ripe fruit became duplicates. Off.
  double trim_radius_fraction = 0.0;

  // Shading: a sphere shows a brightness gradient and a specular highlight, a flat leaf hardly
  // either. Sphere evidence = max((p90 - p10) / median, (max - median) / median) of the
  // instance's gray level; instances below min_shading are dropped unless the share of their
  // dominant colour class (red or yellow-green) reaches strong_colour (above 1: never).
  double min_shading = 0.2;
  double strong_colour = 2.0;

  absl::Status Validate() const;
};

}  // namespace orchard::segmentation
