// SPDX-License-Identifier: Apache-2.0
// The pipeline's frame memory, carved once from one arena (docs/design.md, "Real-time and
// memory rules"): the current frame's gray and RGB planes, the calibration window's
// slots, the window's reference-frame colour, and the ring that keeps frames arriving
// while a model is being learnt.
//
// Frames are kept in gray (the luma) alone, a quarter of gray + RGB: tracking reads
// nothing else, and acquisition reads colour at one frame only, the window's reference
// frame (acquire.h, reference_position: the EM's colour term, link colours, textures
// and colour parts all look at I_0). That frame's RGB gets one plane of its own. At
// 640x480 with the defaults this makes the window 17.6 MiB rather than 70.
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
  cv::Mat gray;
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

/// What the frame memory holds, in bytes, alignment included (for reports and tests).
struct FrameMemory {
  std::size_t current = 0;        // the frame being pushed: gray + RGB
  std::size_t window = 0;         // the window's frames, gray
  std::size_t reference_rgb = 0;  // the window's reference frame, RGB
  std::size_t ring = 0;           // the ring's frames, gray
  std::size_t total() const { return current + window + reference_rgb + ring; }
};

class FrameSlots {
 public:
  /// The planes of width x height frames for a window of `window` and a ring of `ring` frames.
  static FrameMemory bytes_required(int width, int height, int window, int ring);

  /// Carves every plane from `arena`; false when it cannot hold them.
  bool carve(Arena* arena, int width, int height, int window, int ring);
  bool ready() const { return !current_gray.empty(); }

  cv::Mat current_gray, current_rgb;  // the frame being pushed, converted
  std::vector<FrameSlot> window;      // gray
  cv::Mat reference_rgb;              // the colour of the window's reference frame
  std::vector<FrameSlot> ring_slots;  // gray
};

}  // namespace mn::pipeline
