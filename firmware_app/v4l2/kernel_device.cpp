// SPDX-License-Identifier: Apache-2.0
// v4l2::Device on a real kernel driver: a device node opened O_NONBLOCK (so DQBUF
// never blocks the frame loop; poll waits, with a timeout), ioctl, poll and mmap.
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>

#include "v4l2/v4l2_device.h"

namespace mn::daemon::v4l2 {
namespace {

class KernelDevice final : public Device {
 public:
  ~KernelDevice() override { close(); }

  int open(const char* path) override {
    close();
    fd_ = ::open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
    return fd_ < 0 ? -errno : 0;
  }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  int ioctl(unsigned long request, void* arg) override {
    if (fd_ < 0) return -EBADF;
    return ::ioctl(fd_, request, arg) < 0 ? -errno : 0;
  }
  int poll(int timeout_ms) override {
    if (fd_ < 0) return -EBADF;
    pollfd p{fd_, POLLIN | POLLPRI, 0};
    const int n = ::poll(&p, 1, timeout_ms);
    if (n < 0) return -errno;
    return n;  // POLLERR / POLLHUP count as ready: DQBUF then says what went wrong
  }
  void* map(std::size_t length, std::int64_t offset) override {
    if (fd_ < 0) return nullptr;
    void* p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, static_cast<off_t>(offset));
    return p == MAP_FAILED ? nullptr : p;
  }
  void unmap(void* address, std::size_t length) override {
    if (address) ::munmap(address, length);
  }

 private:
  int fd_ = -1;
};

}  // namespace

std::unique_ptr<Device> make_kernel_device() { return std::make_unique<KernelDevice>(); }

}  // namespace mn::daemon::v4l2
