// SPDX-License-Identifier: Apache-2.0
// Counts the process's C++ heap allocations (every operator new), for `bench`'s
// allocs_per_frame. Linking this in replaces the global operator new/delete with
// counting versions; the count is only taken between start and stop.
#pragma once

namespace mn::tools {

/// Whether this build counts (sanitizer builds keep the sanitizer's allocator: no).
bool alloc_counting_available();
/// Starts counting from zero / stops; alloc_count() is the number counted in between.
void alloc_count_start();
void alloc_count_stop();
long alloc_count();

}  // namespace mn::tools
