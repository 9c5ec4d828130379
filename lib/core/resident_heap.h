// SPDX-License-Identifier: Apache-2.0
// How the process's heap keeps what it frees. Acquisition allocates and frees image
// pyramids, likelihood planes and residual maps of a few MiB each, hundreds of times;
// with glibc's defaults most of them go back to the kernel when freed (munmap, or a trim
// of the heap's top) and come back as fresh zeroed pages, one page fault per 4 KiB, on
// the next allocation. On the virtual machines measured here a fault costs about 5 us:
// `marionette bench` gave acquire_s 1.87-2.56 s with glibc's defaults and 1.37-1.81 s
// with these settings, in alternating runs. The daemon and the CLI therefore keep freed
// memory for their next allocation, as real-time Linux processes do (the RT wiki's
// "HOWTO build a simple RT application" turns trimming and mmap off altogether; here
// both are bounded). What stays resident is at most what was in use at the peak.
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

}  // namespace mn
