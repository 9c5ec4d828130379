// SPDX-License-Identifier: Apache-2.0
// The scripted V4L2 device (see fake_v4l2_device.h).
#include "fake_v4l2_device.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace mn::daemon::v4l2::testing {
namespace {

std::uint32_t row_bytes(std::uint32_t fourcc, std::uint32_t width) {
  return fourcc == V4L2_PIX_FMT_YUYV ? 2 * width : fourcc == V4L2_PIX_FMT_MJPEG ? 0 : width;
}

class FakeDevice final : public Device {
 public:
  explicit FakeDevice(FakeCamera* c) : c_(c) {}

  int open(const char*) override {
    c_->open_times_us.push_back(c_->now_us);
    if (c_->open_error) return ++c_->failed_opens, -c_->open_error;
    // Unplugged, the node is gone; vivid-like, it comes back only once every handle is closed.
    if (!c_->plugged || c_->is_open) return ++c_->failed_opens, -ENOENT;
    c_->gone = false;
    c_->is_open = true;
    ++c_->opens;
    return 0;
  }
  void close() override {
    c_->is_open = false;
    c_->streaming = false;
    c_->queued.clear();
    c_->buffers.clear();  // the last handle closed frees the driver's buffers
  }

  int poll(int timeout_ms) override {
    if (!c_->is_open) return -EBADF;
    if (c_->gone) return 1;  // POLLERR: DQBUF says ENODEV
    if (c_->script.empty() || c_->script.front().kind == Step::kTimeout) {
      if (!c_->script.empty()) c_->script.pop_front();
      c_->now_us += static_cast<std::int64_t>(timeout_ms) * 1000;
      return 0;
    }
    if (c_->script.front().kind == Step::kPollEintr) {
      c_->script.pop_front();
      return -EINTR;
    }
    return 1;
  }

  void* map(std::size_t length, std::int64_t offset) override {
    const auto index = static_cast<std::size_t>(offset / kOffsetStep);
    if (!c_->is_open || index >= c_->buffers.size() || length != c_->buffers[index].size()) return nullptr;
    ++c_->mapped;
    return c_->buffers[index].data();
  }
  void unmap(void* address, std::size_t) override {
    if (address) --c_->mapped;
  }

  int ioctl(unsigned long request, void* arg) override {
    if (!c_->is_open) return -EBADF;
    if (c_->gone) return -ENODEV;
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* cap = static_cast<v4l2_capability*>(arg);
        *cap = {};
        std::strcpy(reinterpret_cast<char*>(cap->card), "fake camera");
        cap->capabilities = c_->capabilities | V4L2_CAP_DEVICE_CAPS;
        cap->device_caps = c_->capabilities;
        return 0;
      }
      case VIDIOC_ENUM_FMT: {
        auto* d = static_cast<v4l2_fmtdesc*>(arg);
        if (d->index >= c_->formats.size()) return -EINVAL;
        d->pixelformat = c_->formats[d->index];
        return 0;
      }
      case VIDIOC_S_FMT: {
        if (c_->streaming || !c_->buffers.empty()) return -EBUSY;
        v4l2_pix_format& p = static_cast<v4l2_format*>(arg)->fmt.pix;
        if (c_->substitute_format) p.pixelformat = c_->substitute_format;
        if (c_->answer_width) p.width = static_cast<std::uint32_t>(c_->answer_width);
        if (c_->answer_height) p.height = static_cast<std::uint32_t>(c_->answer_height);
        const std::uint32_t row = row_bytes(p.pixelformat, p.width);
        p.bytesperline = row ? row + c_->row_padding : 0;
        p.sizeimage = p.pixelformat == V4L2_PIX_FMT_MJPEG  ? p.width * p.height
                      : p.pixelformat == V4L2_PIX_FMT_NV12 ? p.bytesperline * p.height * 3 / 2
                                                           : p.bytesperline * p.height;
        p.field = V4L2_FIELD_NONE;
        c_->width = p.width, c_->height = p.height, c_->bytesperline = p.bytesperline;
        c_->sizeimage = p.sizeimage, c_->fourcc = p.pixelformat;
        return 0;
      }
      case VIDIOC_G_PARM:
      case VIDIOC_S_PARM: {
        auto* parm = static_cast<v4l2_streamparm*>(arg);
        if (request == VIDIOC_S_PARM) {
          if (!c_->timeperframe) return -ENOTTY;
          c_->fps_num = parm->parm.capture.timeperframe.numerator;
          c_->fps_den = parm->parm.capture.timeperframe.denominator;
        }
        parm->parm.capture.capability = c_->timeperframe ? V4L2_CAP_TIMEPERFRAME : 0;
        parm->parm.capture.timeperframe = {c_->fps_num, c_->fps_den};
        return 0;
      }
      case VIDIOC_REQBUFS: {
        auto* req = static_cast<v4l2_requestbuffers*>(arg);
        if (req->memory != V4L2_MEMORY_MMAP) return -EINVAL;
        if (c_->streaming) return -EBUSY;
        if (req->count == 0) {
          c_->buffers.clear();
          c_->queued.clear();
          return 0;
        }
        if (c_->enomem_above && static_cast<int>(req->count) > c_->enomem_above) return -ENOMEM;
        req->count = std::min<std::uint32_t>(req->count, static_cast<std::uint32_t>(c_->max_buffers));
        c_->buffers.assign(req->count, std::vector<std::uint8_t>(c_->sizeimage));
        return 0;
      }
      case VIDIOC_QUERYBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (b->index >= c_->buffers.size()) return -EINVAL;
        b->length = static_cast<std::uint32_t>(c_->buffers[b->index].size());
        b->m.offset = b->index * kOffsetStep;
        return 0;
      }
      case VIDIOC_QBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (c_->qbuf_errors > 0 && c_->streaming) return --c_->qbuf_errors, -EIO;  // a failed queue
        if (b->index >= c_->buffers.size()) return -EINVAL;
        if (std::find(c_->queued.begin(), c_->queued.end(), b->index) != c_->queued.end()) return -EINVAL;
        c_->queued.push_back(b->index);
        ++c_->qbufs;
        return 0;
      }
      case VIDIOC_STREAMON:
        if (c_->buffers.empty()) return -EINVAL;
        c_->streaming = true;
        c_->sequence = 0;  // as a driver does: each stream starts at 0
        ++c_->streamons;
        return 0;
      case VIDIOC_STREAMOFF:
        c_->streaming = false;
        c_->queued.clear();  // every buffer back to the application
        ++c_->streamoffs;
        return 0;
      case VIDIOC_DQBUF: return dequeue(static_cast<v4l2_buffer*>(arg));
      default: return -ENOTTY;
    }
  }

 private:
  static constexpr std::uint32_t kOffsetStep = 1u << 24;

  int dequeue(v4l2_buffer* b) {
    if (!c_->streaming) return -EINVAL;
    if (c_->script.empty()) return -EAGAIN;
    const Step s = c_->script.front();
    c_->script.pop_front();
    switch (s.kind) {
      case Step::kEintr: return -EINTR;
      case Step::kEagain:
      case Step::kTimeout:
      case Step::kPollEintr: return -EAGAIN;
      case Step::kEnodev: c_->unplug(); return -ENODEV;
      case Step::kEio:
        if (s.eio_dequeues && !c_->queued.empty()) {
          b->index = c_->queued.front();
          c_->queued.pop_front();
        } else {
          b->index = ~0u;
        }
        return -EIO;
      case Step::kFrame: break;
    }
    if (c_->queued.empty()) return -EAGAIN;  // nothing to fill: the application holds every buffer
    b->index = c_->queued.front();
    c_->queued.pop_front();
    c_->sequence += s.skip;
    b->sequence = c_->sequence++;
    b->flags = c_->timestamp_flags | s.flags | V4L2_BUF_FLAG_DONE;
    const std::int64_t ts = c_->now_us + s.ts_offset_us;
    b->timestamp.tv_sec = ts / 1000000;
    b->timestamp.tv_usec = ts % 1000000;
    std::vector<std::uint8_t>& pixels = c_->buffers[b->index];
    std::fill(pixels.begin(), pixels.end(), static_cast<std::uint8_t>(b->sequence & 0xff));
    b->bytesused = s.bytesused < 0 ? c_->sizeimage : static_cast<std::uint32_t>(s.bytesused);
    c_->now_us += 33333;  // a frame's worth of time passes
    return 0;
  }

  FakeCamera* c_;
};

}  // namespace

std::unique_ptr<Device> make_fake_device(FakeCamera* camera) { return std::make_unique<FakeDevice>(camera); }

}  // namespace mn::daemon::v4l2::testing
