// Copyright 2024 Orchard4D authors.

#include "server/bag/frame_pairing.h"

#include <cmath>
#include <utility>

namespace orchard::bag {

FramePairer::FramePairer(double max_gap_s, bool masks_expected, int max_pending)
    : max_gap_s_(max_gap_s),
      masks_expected_(masks_expected),
      max_pending_(static_cast<size_t>(max_pending < 1 ? 1 : max_pending)) {}

void FramePairer::EmitImagesBefore(double stamp_s) {
  while (!images_.empty() && images_.front().stamp_s < stamp_s) {
    ready_.push_back({std::move(images_.front()), std::nullopt});
    images_.pop_front();
  }
}

void FramePairer::ExpireMasks(double latest_image_s) {
  // Image stamps do not decrease: a mask this far behind the latest image
  // can match no future image.
  while (!masks_.empty() &&
         (masks_.front().stamp_s < latest_image_s - max_gap_s_ || masks_.size() > max_pending_)) {
    unmatched_masks_.push_back(masks_.front().stamp_s);
    masks_.pop_front();
  }
}

void FramePairer::ExpireImages(double latest_mask_s) {
  while (!images_.empty() &&
         (images_.front().stamp_s < latest_mask_s - max_gap_s_ || images_.size() > max_pending_)) {
    ready_.push_back({std::move(images_.front()), std::nullopt});
    images_.pop_front();
  }
}

void FramePairer::AddImage(PendingPayload image) {
  if (!masks_expected_) {
    ready_.push_back({std::move(image), std::nullopt});
    return;
  }
  ExpireMasks(image.stamp_s);
  // The nearest waiting mask within the gap.
  int best = -1;
  double best_gap = max_gap_s_;
  for (size_t i = 0; i < masks_.size(); ++i) {
    const double gap = std::abs(masks_[i].stamp_s - image.stamp_s);
    if (gap <= best_gap) {
      best = static_cast<int>(i);
      best_gap = gap;
    }
  }
  if (best < 0) {
    images_.push_back(std::move(image));
    ExpireImages(masks_.empty() ? -INFINITY : masks_.back().stamp_s);
    return;
  }
  // Masks before the matched one can match no later image.
  for (int i = 0; i < best; ++i) {
    unmatched_masks_.push_back(masks_.front().stamp_s);
    masks_.pop_front();
  }
  EmitImagesBefore(image.stamp_s);
  FramePair pair{std::move(image), std::move(masks_.front())};
  masks_.pop_front();
  ready_.push_back(std::move(pair));
}

void FramePairer::AddMask(PendingPayload mask) {
  if (!masks_expected_) {
    unmatched_masks_.push_back(mask.stamp_s);
    return;
  }
  ExpireImages(mask.stamp_s);
  int best = -1;
  double best_gap = max_gap_s_;
  for (size_t i = 0; i < images_.size(); ++i) {
    const double gap = std::abs(images_[i].stamp_s - mask.stamp_s);
    if (gap <= best_gap) {
      best = static_cast<int>(i);
      best_gap = gap;
    }
  }
  if (best < 0) {
    masks_.push_back(std::move(mask));
    ExpireMasks(images_.empty() ? -INFINITY : images_.back().stamp_s);
    return;
  }
  EmitImagesBefore(images_[best].stamp_s);
  FramePair pair{std::move(images_.front()), std::move(mask)};
  images_.pop_front();
  ready_.push_back(std::move(pair));
}

void FramePairer::Finish() {
  while (!images_.empty()) {
    ready_.push_back({std::move(images_.front()), std::nullopt});
    images_.pop_front();
  }
  while (!masks_.empty()) {
    unmatched_masks_.push_back(masks_.front().stamp_s);
    masks_.pop_front();
  }
}

std::vector<double> FramePairer::TakeUnmatchedMasks() {
  std::vector<double> out;
  out.swap(unmatched_masks_);
  return out;
}

}  // namespace orchard::bag
