// SPDX-License-Identifier: Apache-2.0
// The few system calls V4L2 capture makes, behind one small interface, so that the
// capture logic (v4l2_capture.h) runs unchanged on a real kernel driver
// (make_kernel_device: open/ioctl/poll/mmap on /dev/videoN) and on a scripted fake in
// the unit tests, which injects the faults a real camera shows (EINTR, EAGAIN, EIO,
// ENODEV on unplug, error-flagged and short buffers, sequence gaps) on demand.
//
// Every call returns a negative errno on failure, never throws, and never blocks longer
// than poll's timeout: the device is opened non-blocking.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

namespace mn::daemon::v4l2 {

class Device {
 public:
  virtual ~Device() = default;
  /// Opens the device node; 0 or -errno (-ENOENT while a camera is unplugged).
  virtual int open(const char* path) = 0;
  /// Closes it (buffers must be unmapped first); safe when not open.
  virtual void close() = 0;
  /// One ioctl: 0 or -errno. EINTR is returned, not retried: the caller decides.
  virtual int ioctl(unsigned long request, void* arg) = 0;
  /// Waits up to timeout_ms for a buffer (or an error) to be ready: > 0 ready (DQBUF
  /// says which), 0 timed out, -errno (-EINTR when a signal came).
  virtual int poll(int timeout_ms) = 0;
  /// Maps a buffer's memory (the offset QUERYBUF gave); nullptr on failure.
  virtual void* map(std::size_t length, std::int64_t offset) = 0;
  virtual void unmap(void* address, std::size_t length) = 0;
};

/// The real thing: system calls on a device node.
std::unique_ptr<Device> make_kernel_device();

}  // namespace mn::daemon::v4l2
