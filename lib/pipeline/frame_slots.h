// SPDX-License-Identifier: Apache-2.0
// The pipeline's frame memory, carved once from one arena (DESIGN.md, "Real-time and
// memory rules"): the current frame's gray and RGB planes, the calibration window's
// slots (gray + RGB: acquisition reads both) and the ring that keeps frames arriving
// while a model is being learnt (gray only: tracking reads nothing else, so a ring
// frame costs a quarter of a window frame).
//
// Every plane is a cv::Mat header over arena memory, so copying a frame into a slot is
// a copy of pixels, never an allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/arena.h"

namespace mn::pipeline {

struct FrameSlot {
  cv::Mat gray, rgb;  // rgb is empty for ring slots
  int frame = 0;
  std::int64_t t_us = 0;
};

/// A first-in first-out ring of gray frames over fixed slots.
class FrameRing {
 public:
  void attach(std::vector<FrameSlot>* slots) { slots_ = slots; }
  int capacity() const { return slots_ ? static_cast<int>(slots_->size()) : 0; }
  int size() const { return count_; }
  bool empty() const { return count_ == 0; }
  bool full() const { return count_ == capacity(); }
  /// The slot the next frame goes into; call push_commit() once it is filled. Not when full.
  FrameSlot& back_slot() { return (*slots_)[static_cast<std::size_t>((head_ + count_) % capacity())]; }
  void push_commit() { ++count_; }
  const FrameSlot& front() const { return (*slots_)[static_cast<std::size_t>(head_)]; }
  void pop() {
    head_ = (head_ + 1) % capacity();
    --count_;
  }
  void clear() { head_ = count_ = 0; }

 private:
  std::vector<FrameSlot>* slots_ = nullptr;
  int head_ = 0, count_ = 0;
};

class FrameSlots {
 public:
  /// Bytes the planes of width x height frames need for a window of `window` and a ring
  /// of `ring` frames, alignment included.
  static std::size_t bytes_required(int width, int height, int window, int ring);

  /// Carves every plane from `arena`; false when it cannot hold them.
  bool carve(Arena* arena, int width, int height, int window, int ring);
  bool ready() const { return !current_gray.empty(); }

  cv::Mat current_gray, current_rgb;  // the frame being pushed, converted
  std::vector<FrameSlot> window;      // gray + rgb
  std::vector<FrameSlot> ring_slots;  // gray only
};

}  // namespace mn::pipeline
