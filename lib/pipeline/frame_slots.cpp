// SPDX-License-Identifier: Apache-2.0
// The pipeline's frame memory (see frame_slots.h).
#include "pipeline/frame_slots.h"

namespace mn::pipeline {
namespace {

constexpr std::size_t kAlign = 64;

std::size_t row_bytes(int width, int channels) {
  const std::size_t b = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  return (b + kAlign - 1) / kAlign * kAlign;  // rows start aligned for the SIMD kernels
}

std::size_t plane_bytes(int width, int height, int channels) {
  return row_bytes(width, channels) * static_cast<std::size_t>(height) + kAlign;
}

bool carve_plane(Arena* a, int width, int height, int channels, cv::Mat* out) {
  const std::size_t step = row_bytes(width, channels);
  void* p = a->allocate(step * static_cast<std::size_t>(height), kAlign);
  if (!p) return false;
  *out = cv::Mat(height, width, CV_8UC(channels), p, step);
  return true;
}

}  // namespace

FrameMemory FrameSlots::bytes_required(int width, int height, int window, int ring) {
  const std::size_t gray = plane_bytes(width, height, 1), rgb = plane_bytes(width, height, 3);
  FrameMemory m;
  m.current = gray + rgb;
  m.window = gray * static_cast<std::size_t>(window);
  m.reference_rgb = rgb;
  m.ring = gray * static_cast<std::size_t>(ring);
  return m;
}

bool FrameSlots::carve(Arena* a, int width, int height, int window_frames, int ring_frames) {
  if (!carve_plane(a, width, height, 1, &current_gray) || !carve_plane(a, width, height, 3, &current_rgb)) return false;
  window.assign(static_cast<std::size_t>(window_frames), FrameSlot{});
  for (FrameSlot& s : window)
    if (!carve_plane(a, width, height, 1, &s.gray)) return false;
  if (!carve_plane(a, width, height, 3, &reference_rgb)) return false;
  ring_slots.assign(static_cast<std::size_t>(ring_frames), FrameSlot{});
  for (FrameSlot& s : ring_slots)
    if (!carve_plane(a, width, height, 1, &s.gray)) return false;
  return true;
}

}  // namespace mn::pipeline
