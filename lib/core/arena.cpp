// SPDX-License-Identifier: Apache-2.0
// Fixed arena (see arena.h).
#include "core/arena.h"

#include <cstdlib>
#include <new>

namespace mn {

Arena::Arena(void* memory, std::size_t size) : base_(static_cast<unsigned char*>(memory)), size_(memory ? size : 0) {}

Arena::Arena(std::size_t size) : owned_(true) {
  // aligned_alloc wants a size that is a multiple of the alignment.
  const std::size_t rounded = (size + 63) / 64 * 64;
  base_ = static_cast<unsigned char*>(rounded ? std::aligned_alloc(64, rounded) : nullptr);
  size_ = base_ ? size : 0;
}

Arena::~Arena() {
  if (owned_) std::free(base_);
}

void* Arena::allocate(std::size_t bytes, std::size_t align) {
  if (base_ == nullptr || align == 0 || (align & (align - 1)) != 0 || align > 4096) return nullptr;
  const auto addr = reinterpret_cast<std::uintptr_t>(base_) + used_;
  const std::size_t pad = (align - addr % align) % align;
  if (pad > size_ - used_ || bytes > size_ - used_ - pad) return nullptr;
  void* p = base_ + used_ + pad;
  used_ += pad + bytes;
  if (used_ > high_water_) high_water_ = used_;
  return p;
}

void Arena::rewind(std::size_t mark) {
  if (mark <= used_) used_ = mark;
}

}  // namespace mn
