// SPDX-License-Identifier: Apache-2.0
// How the process's heap keeps what it frees. Acquisition allocates and frees image
// pyramids, likelihood planes and residual maps of a few MiB each, hundreds of times;
// with glibc's defaults most of them go back to the kernel when freed (munmap, or a trim
// of the heap's top) and come back as fresh zeroed pages, one page fault per 4 KiB, on
// the next allocation. On a virtual machine those faults cost acquisition more than its
// arithmetic (docs/results.md, "History"). The daemon and the CLI therefore keep freed
// memory for their next allocation, as real-time Linux processes do (the RT wiki's
// "HOWTO build a simple RT application" turns trimming and mmap off altogether; here
// both are bounded). What stays resident is, per heap arena, at most what that arena had
// in use at its peak, and release_freed_memory() hands it back once a model is learnt.
#pragma once

#include <cstddef>

namespace mn {

/// Allocations up to kResidentMmapThreshold come from the heap rather than their own
/// mapping, and up to kResidentTrimThreshold of free memory at the heap's top stays
/// mapped. Process-wide; call once at start, before any thread. Returns false (and
/// changes nothing further) where the C library has no such settings or refuses them.
bool keep_freed_memory_resident();

inline constexpr std::size_t kResidentMmapThreshold = std::size_t{32} << 20;   // glibc's largest on 64-bit
inline constexpr std::size_t kResidentTrimThreshold = std::size_t{256} << 20;  // above any acquisition's peak

/// Returns to the kernel the free memory of every heap arena (glibc's malloc_trim): the
/// pipeline calls it when an acquisition ends, so that a tracking daemon does not keep
/// acquisition's peak mapped for hours; the next acquisition takes its page faults once
/// more. Nothing where the C library has no such call.
void release_freed_memory();

}  // namespace mn
