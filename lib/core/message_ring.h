// SPDX-License-Identifier: Apache-2.0
// A queue of whole messages (pose-stream lines) over a fixed byte ring: behind
// mn_tracker_next_message() (lines kept for a caller that polls) and behind each
// daemon client's send queue. When the reader does not keep up, the oldest whole
// messages go first (counted), so the newest state and pose are always there and
// memory never grows.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mn {

class MessageRing {
 public:
  /// Uses [memory, memory + bytes); the caller keeps it alive.
  void attach(char* memory, std::size_t bytes) {
    buf_ = memory;
    cap_ = bytes;
    clear();
  }
  static constexpr std::size_t kHeader = sizeof(std::uint32_t);  // each message's length prefix

  /// Queues one message, dropping the oldest ones until it fits; a message longer than
  /// the whole queue is dropped itself. Both count in dropped().
  void push(const char* data, std::size_t length);
  /// The oldest message's length, or 0 when the queue is empty.
  std::size_t front_length() const;
  /// Copies the oldest message into out (at least front_length() bytes) and removes it.
  void pop(char* out);
  bool empty() const { return count_ == 0; }
  std::size_t count() const { return count_; }
  long dropped() const { return dropped_; }
  void clear() { head_ = used_ = count_ = 0; }

 private:
  void copy_in(std::size_t at, const void* src, std::size_t n);
  void copy_out(std::size_t at, void* dst, std::size_t n) const;
  void drop_front();

  char* buf_ = nullptr;
  std::size_t cap_ = 0, head_ = 0, used_ = 0, count_ = 0;
  long dropped_ = 0;
};

}  // namespace mn
