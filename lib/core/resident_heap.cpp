// SPDX-License-Identifier: Apache-2.0
// keep_freed_memory_resident (see resident_heap.h for why).
#include "core/resident_heap.h"

#include <climits>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace mn {

static_assert(kResidentMmapThreshold <= INT_MAX && kResidentTrimThreshold <= INT_MAX, "mallopt takes an int");

bool keep_freed_memory_resident() {
#if defined(__GLIBC__)
  // Setting either turns off glibc's dynamic threshold, which otherwise maps every
  // allocation over 128 KiB until one of that size has been freed: the trim threshold
  // alone made acquisition three times slower, so both are set, mmap first.
  if (mallopt(M_MMAP_THRESHOLD, static_cast<int>(kResidentMmapThreshold)) != 1) return false;
  return mallopt(M_TRIM_THRESHOLD, static_cast<int>(kResidentTrimThreshold)) == 1;
#else
  return false;
#endif
}

void release_freed_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace mn
