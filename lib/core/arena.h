// SPDX-License-Identifier: Apache-2.0
// A fixed arena: one block, sized at create time, from which everything the
// per-frame path needs is carved (docs/design.md, "Real-time and memory rules").
//
// Allocation is a pointer bump, never a call to malloc, and never frees one piece:
// the arena is rewound as a whole (to a mark or to empty). When it is exhausted it
// returns nullptr rather than growing, so an under-sized configuration shows up as
// a status at create time, not as a heap allocation in the frame loop.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mn {

class Arena {
 public:
  /// Borrows [memory, memory + size); the caller keeps it alive and frees it.
  Arena(void* memory, std::size_t size);
  /// Allocates its one block of `size` bytes itself (64-byte aligned) and frees it at destruction.
  explicit Arena(std::size_t size);
  ~Arena();
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  /// `bytes` bytes aligned to `align` (a power of two, <= 4096), or nullptr when the
  /// arena cannot hold them (or `align` is not a power of two). Zero bytes gives a
  /// valid, unique-enough pointer that must not be dereferenced.
  void* allocate(std::size_t bytes, std::size_t align = alignof(std::max_align_t));

  /// `count` default-initialised T's (no constructors run: for trivial types).
  template <typename T>
  T* allocate_array(std::size_t count) {
    if (count > (SIZE_MAX / sizeof(T))) return nullptr;
    return static_cast<T*>(allocate(count * sizeof(T), alignof(T) < 64 ? 64 : alignof(T)));
  }

  std::size_t capacity() const { return size_; }
  std::size_t used() const { return used_; }
  /// The most bytes ever in use since creation (or the last reset_high_water()).
  std::size_t high_water() const { return high_water_; }
  void reset_high_water() { high_water_ = used_; }

  /// A position to rewind to: everything allocated after mark() is released by rewind().
  std::size_t mark() const { return used_; }
  void rewind(std::size_t mark);
  void reset() { rewind(0); }

  /// Whether the arena owns its block (created with Arena(size)).
  bool owns_memory() const { return owned_; }
  bool valid() const { return base_ != nullptr; }

 private:
  unsigned char* base_ = nullptr;
  std::size_t size_ = 0;
  std::size_t used_ = 0;
  std::size_t high_water_ = 0;
  bool owned_ = false;
};

}  // namespace mn
