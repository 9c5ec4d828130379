// SPDX-License-Identifier: Apache-2.0
// A byte ring of length-prefixed messages (see message_ring.h).
#include "core/message_ring.h"

#include <algorithm>
#include <cstring>

namespace mn {

void MessageRing::copy_in(std::size_t at, const void* src, std::size_t n) {
  const auto* s = static_cast<const char*>(src);
  at %= cap_;
  const std::size_t first = std::min(n, cap_ - at);
  std::memcpy(buf_ + at, s, first);
  std::memcpy(buf_, s + first, n - first);
}

void MessageRing::copy_out(std::size_t at, void* dst, std::size_t n) const {
  auto* d = static_cast<char*>(dst);
  at %= cap_;
  const std::size_t first = std::min(n, cap_ - at);
  std::memcpy(d, buf_ + at, first);
  std::memcpy(d + first, buf_, n - first);
}

std::size_t MessageRing::front_length() const {
  if (count_ == 0) return 0;
  std::uint32_t n = 0;
  copy_out(head_, &n, kHeader);
  return n;
}

void MessageRing::drop_front() {
  const std::size_t n = front_length();
  head_ = (head_ + kHeader + n) % cap_;
  used_ -= kHeader + n;
  --count_;
  ++dropped_;
}

void MessageRing::push(const char* data, std::size_t length) {
  const std::size_t need = kHeader + length;
  if (need > cap_ || length > UINT32_MAX) {
    ++dropped_;
    return;
  }
  while (cap_ - used_ < need) drop_front();
  const auto n = static_cast<std::uint32_t>(length);
  copy_in(head_ + used_, &n, kHeader);
  copy_in(head_ + used_ + kHeader, data, length);
  used_ += need;
  ++count_;
}

void MessageRing::pop(char* out) {
  if (count_ == 0) return;
  const std::size_t n = front_length();
  copy_out(head_ + kHeader, out, n);
  head_ = (head_ + kHeader + n) % cap_;
  used_ -= kHeader + n;
  --count_;
}

}  // namespace mn
