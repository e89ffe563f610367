// Copyright 2024 Orchard4D authors.

#include "server/bag/stamp_order.h"

namespace orchard::bag {

StampVerdict StampOrder::Check(double stamp_s) {
  if (!any_) {
    any_ = true;
    latest_s_ = stamp_s;
    return StampVerdict::kFirst;
  }
  const double step = stamp_s - latest_s_;
  if (step == 0.0) return StampVerdict::kDuplicate;
  if (step < -clock_jump_s_) return StampVerdict::kClockJump;
  if (step < 0.0) return StampVerdict::kOutOfOrder;
  latest_s_ = stamp_s;
  return step > clock_jump_s_ ? StampVerdict::kForwardJump : StampVerdict::kForward;
}

}  // namespace orchard::bag
