// Copyright 2024 Orchard4D authors.
//
// Pairs camera images with fruit masks by header stamp. Images and masks may
// arrive in either order and a little apart; each topic's stamps must not
// decrease (frame_source's stamp checks make sure). Payloads stay undecoded
// (a decode function each) until a frame is delivered, so skipped images cost
// nothing. No ROS types here.

#ifndef ORCHARD_SERVER_BAG_FRAME_PAIRING_H_
#define ORCHARD_SERVER_BAG_FRAME_PAIRING_H_

#include <deque>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"

namespace orchard::bag {

using LazyMat = std::function<absl::StatusOr<cv::Mat>()>;

struct PendingPayload {
  double stamp_s = 0.0;  // header stamp
  LazyMat decode;
};

struct FramePair {
  PendingPayload image;
  std::optional<PendingPayload> mask;  // nullopt: no mask matched this image
};

class FramePairer {
 public:
  // With `masks_expected` false every image is a frame at once. Otherwise an
  // image waits for the mask nearest in stamp within `max_gap_s`; it is given
  // up (a frame without mask) when a later mask shows its mask will not come,
  // when more than `max_pending` images wait, or at Finish().
  FramePairer(double max_gap_s, bool masks_expected, int max_pending);

  void AddImage(PendingPayload image);
  void AddMask(PendingPayload mask);
  // Gives up everything still waiting.
  void Finish();

  // Frames in image stamp order, and the stamps of masks that matched no
  // image; the caller takes them after each Add / Finish.
  std::deque<FramePair>& ready() { return ready_; }
  std::vector<double> TakeUnmatchedMasks();
  size_t pending_images() const { return images_.size(); }
  size_t pending_masks() const { return masks_.size(); }

 private:
  void EmitImagesBefore(double stamp_s);
  void ExpireMasks(double latest_image_s);
  void ExpireImages(double latest_mask_s);

  double max_gap_s_;
  bool masks_expected_;
  size_t max_pending_;
  std::deque<PendingPayload> images_;  // stamp order
  std::deque<PendingPayload> masks_;   // stamp order
  std::deque<FramePair> ready_;
  std::vector<double> unmatched_masks_;
};

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_FRAME_PAIRING_H_
