// Copyright 2024 Orchard4D authors.
//
// Per-topic header stamp checks of the frame source: a stream must move
// forward in time; a step back of more than the clock-jump threshold is a
// clock jump.

#ifndef ORCHARD_SERVER_BAG_STAMP_ORDER_H_
#define ORCHARD_SERVER_BAG_STAMP_ORDER_H_

namespace orchard::bag {

enum class StampVerdict {
  kFirst,        // the topic's first stamp: accepted
  kForward,      // later than the latest accepted one: accepted
  kForwardJump,  // later by more than the threshold: accepted, worth a warning
  kDuplicate,    // equal to the latest accepted one: skip
  kOutOfOrder,   // earlier by at most the threshold: skip
  kClockJump,    // earlier by more than the threshold: skip
};

inline bool Accepted(StampVerdict verdict) {
  return verdict == StampVerdict::kFirst || verdict == StampVerdict::kForward ||
         verdict == StampVerdict::kForwardJump;
}

class StampOrder {
 public:
  explicit StampOrder(double clock_jump_s) : clock_jump_s_(clock_jump_s) {}

  // Judges `stamp_s` against the latest accepted stamp; accepted stamps
  // become the latest.
  StampVerdict Check(double stamp_s);
  double latest() const { return latest_s_; }

 private:
  double clock_jump_s_;
  bool any_ = false;
  double latest_s_ = 0.0;
};

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_STAMP_ORDER_H_
