// SPDX-License-Identifier: Apache-2.0
// V4L2 mmap capture and its fault handling (see v4l2_capture.h for the whole story).
#include "v4l2/v4l2_capture.h"

#include <linux/videodev2.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace mn::daemon::v4l2 {

namespace {

constexpr int kMaxBuffers = 32;                  // more than any driver hands out for 4 asked
constexpr int kEintrRetries = 3;                 // DQBUF interrupted this often in a row: next call
constexpr int kEioBeforeRestart = 8;             // DQBUF failing with EIO this often in a row: restart the stream
constexpr std::uint32_t kMaxFormats = 64;        // ENUM_FMT indices asked, more than any driver lists
constexpr int kMinSide = 16, kMaxSide = 8192;    // pixels: a frame size outside is the driver's mistake
constexpr std::uint32_t kFpsScale = 1000;        // S_PARM asks for fps as (fps * this) / this
constexpr std::int64_t kNotReadyPauseUs = 1000;  // poll said ready but DQBUF had nothing: pause this long
// After a restart our sequence resumes this far past the last one, so the tracker sees
// the frames a restart may have lost as a gap.
constexpr std::int64_t kSequenceStepAfterRestart = 2;
// A step of the driver's 32-bit sequence this large (or 0) is the sequence going back.
constexpr std::uint32_t kSequenceBackwards = 0x80000000u;
// A CLOCK_MONOTONIC buffer timestamp this far ahead of or behind the dequeue time is
// not the capture time (a driver's clock gone wrong).
constexpr std::int64_t kTimestampAheadUs = 1000000, kTimestampBehindUs = 10000000;
constexpr std::uint32_t kWantedFormats[] = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_GREY,
                                            V4L2_PIX_FMT_MJPEG};

std::string errno_text(int negative_errno) { return std::strerror(-negative_errno); }

// A device path inside a JSON string: quotes, backslashes and control bytes escaped.
std::string json_escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char u[8];
      std::snprintf(u, sizeof u, "\\u%04x", static_cast<unsigned>(c));
      out += u;
    } else {
      out += c;
    }
  }
  return out;
}

std::int64_t us_of_ms(int ms) { return static_cast<std::int64_t>(ms) * 1000; }

void system_sleep_us(std::int64_t us) {
  if (us <= 0) return;
  timespec ts{static_cast<time_t>(us / 1000000), static_cast<long>(us % 1000000) * 1000};
  nanosleep(&ts, nullptr);
}

// Bytes per row a format needs at least, and bytes a whole frame needs at least.
std::uint32_t min_bytesperline(std::uint32_t fourcc, int width) {
  const auto w = static_cast<std::uint32_t>(width);
  return fourcc == V4L2_PIX_FMT_YUYV ? 2 * w : fourcc == V4L2_PIX_FMT_MJPEG ? 0 : w;
}
std::uint32_t min_frame_bytes(std::uint32_t fourcc, std::uint32_t bytesperline, int height) {
  const auto h = static_cast<std::uint32_t>(height);
  if (fourcc == V4L2_PIX_FMT_MJPEG) return 1;  // any size; the decoder judges the picture
  if (fourcc == V4L2_PIX_FMT_NV12) return bytesperline * h + bytesperline * ((h + 1) / 2);
  return bytesperline * h;
}

}  // namespace

std::string fourcc_name(std::uint32_t f) {
  char s[5] = {static_cast<char>(f & 0xff), static_cast<char>((f >> 8) & 0xff), static_cast<char>((f >> 16) & 0xff),
               static_cast<char>((f >> 24) & 0xff), 0};
  for (int i = 0; i < 4; ++i)
    if (s[i] < 32 || s[i] > 126) s[i] = '?';
  std::string name(s);
  while (!name.empty() && name.back() == ' ') name.pop_back();
  return name;
}

bool parse_capture_format(const std::string& name, std::uint32_t* fourcc) {
  // The config's names ([source] format); MJPEG's fourcc reads "MJPG".
  static constexpr struct {
    const char* name;
    std::uint32_t fourcc;
  } kNames[] = {{"auto", 0},
                {"YUYV", V4L2_PIX_FMT_YUYV},
                {"NV12", V4L2_PIX_FMT_NV12},
                {"GREY", V4L2_PIX_FMT_GREY},
                {"MJPEG", V4L2_PIX_FMT_MJPEG}};
  for (const auto& n : kNames)
    if (name == n.name) return *fourcc = n.fourcc, true;
  return false;
}

mn_pixel_format pixel_format_of(std::uint32_t fourcc) {
  switch (fourcc) {
    case V4L2_PIX_FMT_YUYV: return MN_PIXEL_YUYV;
    case V4L2_PIX_FMT_NV12: return MN_PIXEL_NV12;
    case V4L2_PIX_FMT_MJPEG: return MN_PIXEL_MJPEG;
    default: return MN_PIXEL_GREY;
  }
}

struct Capture::Buffer {
  void* address = nullptr;
  std::size_t length = 0;
  bool queued = false;  // with the driver (ours to re-queue when false)
};

Capture::Capture(std::unique_ptr<Device> device, CaptureOptions options, EventSink events, Clock clock)
    : device_(std::move(device)),
      options_(std::move(options)),
      events_(std::move(events)),
      clock_(std::move(clock)),
      buffers_(new Buffer[kMaxBuffers]),
      device_json_(json_escaped(options_.device)) {
  if (!clock_.now_us) clock_.now_us = monotonic_us;  // (clock.cpp, the daemon's one clock)
  if (!clock_.sleep_us) clock_.sleep_us = system_sleep_us;
  reopen_delay_ms_ = options_.reopen_initial_ms;
}

Capture::~Capture() { stop(); }

bool Capture::streaming() const { return open_; }

void Capture::say(Level level, const std::string& text) const {
  if (events_) events_(level, options_.device + ": " + text);
}

bool Capture::open(std::string* why) {
  if (!start(why)) return false;
  ever_opened_ = true;
  char line[256];
  std::snprintf(line, sizeof line, "streaming %s %dx%d, bytesperline %u, sizeimage %u, %d buffers, %.2f fps",
                fourcc_name(negotiated_.fourcc).c_str(), negotiated_.width, negotiated_.height,
                negotiated_.bytesperline, negotiated_.sizeimage, negotiated_.buffers, negotiated_.fps);
  say(Level::kNotice, line);
  return true;
}

bool Capture::start(std::string* why) {
  const std::string& dev = options_.device;
  int r = device_->open(dev.c_str());
  if (r < 0) {
    *why = dev + ": " + errno_text(r);
    if (r == -ENOENT) *why += " (is the camera plugged in?)";
    if (r == -EACCES) *why += " (is the daemon's user in the video group?)";
    return false;
  }
  v4l2_capability cap{};
  if ((r = device_->ioctl(VIDIOC_QUERYCAP, &cap)) < 0) {
    *why = dev + ": not a V4L2 device (VIDIOC_QUERYCAP: " + errno_text(r) + ")";
    device_->close();
    return false;
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    *why =
        dev + ": " + reinterpret_cast<const char*>(cap.card) + " is not a streaming video capture device" +
        ((caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) ? " (it takes only the multi-planar API, which is not supported)" : "");
    device_->close();
    return false;
  }
  if (!negotiate(why) || !map_buffers(why)) {
    stop();
    return false;
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if ((r = device_->ioctl(VIDIOC_STREAMON, &type)) < 0) {
    *why = dev + ": VIDIOC_STREAMON: " + errno_text(r);
    stop();
    return false;
  }
  open_ = true;
  have_sequence_ = false;
  stalled_once_ = false;
  last_frame_us_ = now();
  return true;
}

bool Capture::negotiate(std::string* why) {
  std::uint32_t chosen = 0;
  v4l2_format fmt{};
  if (!choose_format(&chosen, why) || !set_format(chosen, &fmt, why) || !check_format(chosen, fmt.fmt.pix, why))
    return false;
  const v4l2_pix_format& p = fmt.fmt.pix;
  negotiated_.fourcc = chosen;
  negotiated_.width = static_cast<int>(p.width);
  negotiated_.height = static_cast<int>(p.height);
  negotiated_.bytesperline = p.bytesperline;
  negotiated_.sizeimage = p.sizeimage;
  negotiated_.min_bytes = min_frame_bytes(chosen, p.bytesperline, negotiated_.height);
  negotiate_fps();
  return true;
}

bool Capture::choose_format(std::uint32_t* chosen, std::string* why) {
  const std::string& dev = options_.device;
  std::vector<std::uint32_t> offered;
  for (std::uint32_t i = 0; i < kMaxFormats; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (device_->ioctl(VIDIOC_ENUM_FMT, &d) < 0) break;
    offered.push_back(d.pixelformat);
  }
  std::string offered_text;
  for (std::uint32_t f : offered) offered_text += (offered_text.empty() ? "" : ", ") + fourcc_name(f);
  auto is_offered = [&](std::uint32_t f) { return std::find(offered.begin(), offered.end(), f) != offered.end(); };
  if (options_.fourcc != 0) {
    if (!is_offered(options_.fourcc)) {
      *why = dev + ": does not offer " + fourcc_name(options_.fourcc) + " (it offers " +
             (offered_text.empty() ? "nothing" : offered_text) + ")";
      return false;
    }
    *chosen = options_.fourcc;
    return true;
  }
  for (std::uint32_t f : kWantedFormats)
    if (is_offered(f)) {
      *chosen = f;
      return true;
    }
  *why = dev + ": offers none of YUYV, NV12, GREY, MJPEG (it offers " +
         (offered_text.empty() ? "nothing" : offered_text) + ")";
  return false;
}

bool Capture::set_format(std::uint32_t chosen, v4l2_format* fmt, std::string* why) {
  const std::string& dev = options_.device;
  *fmt = {};
  fmt->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt->fmt.pix.width = static_cast<std::uint32_t>(options_.width);
  fmt->fmt.pix.height = static_cast<std::uint32_t>(options_.height);
  fmt->fmt.pix.pixelformat = chosen;
  fmt->fmt.pix.field = V4L2_FIELD_NONE;
  if (const int r = device_->ioctl(VIDIOC_S_FMT, fmt); r < 0) {
    *why = dev + ": VIDIOC_S_FMT " + fourcc_name(chosen) + ": " + errno_text(r);
    return false;
  }
  // What the driver answered is what it will deliver: honour it, check it makes sense.
  if (fmt->fmt.pix.pixelformat != chosen) {
    *why = dev + ": asked for " + fourcc_name(chosen) + ", the driver gave " + fourcc_name(fmt->fmt.pix.pixelformat);
    return false;
  }
  return true;
}

bool Capture::check_format(std::uint32_t chosen, const v4l2_pix_format& p, std::string* why) {
  const std::string& dev = options_.device;
  const int w = static_cast<int>(p.width), h = static_cast<int>(p.height);
  if (w < kMinSide || h < kMinSide || w > kMaxSide || h > kMaxSide) {
    *why = dev + ": the driver gave a " + std::to_string(p.width) + "x" + std::to_string(p.height) + " frame";
    return false;
  }
  if (p.bytesperline < min_bytesperline(chosen, w)) {
    *why = dev + ": bytesperline " + std::to_string(p.bytesperline) + " is too small for " + std::to_string(w) +
           " pixels of " + fourcc_name(chosen);
    return false;
  }
  const std::uint32_t need = min_frame_bytes(chosen, p.bytesperline, h);
  if (p.sizeimage < need) {
    *why = dev + ": sizeimage " + std::to_string(p.sizeimage) + " is smaller than a " + std::to_string(w) + "x" +
           std::to_string(h) + " " + fourcc_name(chosen) + " frame (" + std::to_string(need) + " bytes)";
    return false;
  }
  if (p.field != V4L2_FIELD_NONE && p.field != V4L2_FIELD_ANY)
    say(Level::kWarning, "the driver delivers interlaced fields (field " + std::to_string(p.field) +
                             "); they are tracked as whole frames");
  if (w != options_.width || h != options_.height)
    say(Level::kInfo, "asked for " + std::to_string(options_.width) + "x" + std::to_string(options_.height) +
                          ", the driver gave " + std::to_string(w) + "x" + std::to_string(h));
  // A device coming back after an unplug must deliver what the tracker was made for.
  if (ever_opened_ && (w != negotiated_.width || h != negotiated_.height || chosen != negotiated_.fourcc)) {
    *why = dev + ": came back as " + fourcc_name(chosen) + " " + std::to_string(w) + "x" + std::to_string(h) +
           ", not the " + fourcc_name(negotiated_.fourcc) + " " + std::to_string(negotiated_.width) + "x" +
           std::to_string(negotiated_.height) + " the tracker was made for";
    return false;
  }
  return true;
}

void Capture::negotiate_fps() {
  // The frame rate: asked for with S_PARM when the driver takes it, read back either way.
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  negotiated_.fps = 0;
  if (device_->ioctl(VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    parm.parm.capture.timeperframe.numerator = kFpsScale;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(options_.fps * kFpsScale));
    if (const int r = device_->ioctl(VIDIOC_S_PARM, &parm); r < 0)
      say(Level::kWarning, "VIDIOC_S_PARM " + std::to_string(options_.fps) + " fps: " + errno_text(r));
  }
  const v4l2_fract& tpf = parm.parm.capture.timeperframe;
  if (tpf.numerator != 0 && tpf.denominator != 0)
    negotiated_.fps = static_cast<double>(tpf.denominator) / static_cast<double>(tpf.numerator);
}

bool Capture::map_buffers(std::string* why) {
  const std::string& dev = options_.device;
  v4l2_requestbuffers req{};
  int r = -EINVAL;
  // Fewer buffers when the driver refuses the count (ENOMEM), never under 2.
  for (int count = std::clamp(options_.buffers, 2, kMaxBuffers); count >= 2; --count) {
    req = {};
    req.count = static_cast<std::uint32_t>(count);
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    r = device_->ioctl(VIDIOC_REQBUFS, &req);
    if (r != -ENOMEM) break;
  }
  if (r < 0) {
    *why = dev + ": VIDIOC_REQBUFS (mmap): " + errno_text(r);
    return false;
  }
  if (req.count < 2 || req.count > static_cast<std::uint32_t>(kMaxBuffers)) {
    *why = dev + ": the driver gives " + std::to_string(req.count) + " buffers; streaming needs 2 to " +
           std::to_string(kMaxBuffers);
    return false;
  }
  buffer_count_ = static_cast<int>(req.count);
  negotiated_.buffers = buffer_count_;
  for (int i = 0; i < buffer_count_; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = static_cast<std::uint32_t>(i);
    if ((r = device_->ioctl(VIDIOC_QUERYBUF, &b)) < 0) {
      *why = dev + ": VIDIOC_QUERYBUF " + std::to_string(i) + ": " + errno_text(r);
      return false;
    }
    if (b.length < negotiated_.min_bytes) {
      *why = dev + ": buffer " + std::to_string(i) + " holds " + std::to_string(b.length) + " bytes, a frame needs " +
             std::to_string(negotiated_.min_bytes);
      return false;
    }
    buffers_[i].length = b.length;
    buffers_[i].address = device_->map(b.length, b.m.offset);
    if (!buffers_[i].address) {
      *why = dev + ": mmap of buffer " + std::to_string(i) + " failed";
      return false;
    }
  }
  for (int i = 0; i < buffer_count_; ++i)
    if ((r = queue(i)) < 0) {
      *why = dev + ": VIDIOC_QBUF " + std::to_string(i) + ": " + errno_text(r);
      return false;
    }
  return true;
}

int Capture::queue(int index) {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = static_cast<std::uint32_t>(index);
  int r = 0;
  for (int attempt = 0; attempt < kEintrRetries; ++attempt)
    if ((r = device_->ioctl(VIDIOC_QBUF, &b)) != -EINTR) break;
  if (r == -EINVAL) r = 0;  // the driver had it already (after an EIO that did not dequeue it)
  if (r == 0) buffers_[index].queued = true;
  return r;
}

void Capture::stop() {
  if (open_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    device_->ioctl(VIDIOC_STREAMOFF, &type);
  }
  for (int i = 0; i < buffer_count_; ++i) {
    device_->unmap(buffers_[i].address, buffers_[i].length);
    buffers_[i] = Buffer{};
  }
  if (buffer_count_ > 0) {
    v4l2_requestbuffers req{};  // count 0 frees the driver's buffers
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    device_->ioctl(VIDIOC_REQBUFS, &req);
  }
  buffer_count_ = 0;
  held_ = -1;
  open_ = false;
  device_->close();
}

void Capture::lost(const std::string& what) {
  stop();
  ++counters_.reopens;  // counted when closed: the reopen is what follows
  lost_since_us_ = now();
  next_reopen_us_ = lost_since_us_;  // the first attempt at once (a stall), then with back-off
  reopen_delay_ms_ = options_.reopen_initial_ms;
  say(Level::kWarning, what + ": closed; reopening until it is back");
}

bool Capture::restart_stream(std::string* why) {
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  device_->ioctl(VIDIOC_STREAMOFF, &type);  // returns every buffer to us, dequeued
  for (int i = 0; i < buffer_count_; ++i) buffers_[i].queued = false;
  held_ = -1;
  int r = 0;
  for (int i = 0; i < buffer_count_; ++i)
    if ((r = queue(i)) < 0) {
      *why = options_.device + ": VIDIOC_QBUF after a stream restart: " + errno_text(r);
      return false;
    }
  r = device_->ioctl(VIDIOC_STREAMON, &type);
  if (r < 0) {
    *why = options_.device + ": VIDIOC_STREAMON after a stream restart: " + errno_text(r);
    return false;
  }
  have_sequence_ = false;
  last_frame_us_ = now();
  return true;
}

Source::Next Capture::next(CapturedFrame* out, std::string* why) {
  why->clear();
  // The caller is done with the last frame: its buffer goes back to the driver.
  if (open_ && held_ >= 0 && !give_back(why)) return Source::Next::kRetry;
  if (!open_ && !reopen(why)) return Source::Next::kRetry;
  if (stalled(why)) return Source::Next::kRetry;
  v4l2_buffer b{};
  if (!dequeue(&b, why)) return Source::Next::kRetry;
  const int index = static_cast<int>(b.index);
  buffers_[index].queued = false;
  last_frame_us_ = now();
  stalled_once_ = false;
  const std::int64_t sequence = sequence_of(b.sequence);
  if (skipped(b, sequence, why)) return Source::Next::kRetry;
  const std::int64_t ts = timestamp_of(b);
  last_sequence_ = sequence;
  deliver(b, sequence, ts, out);
  return Source::Next::kFrame;
}

bool Capture::give_back(std::string* why) {
  const int h = held_;
  held_ = -1;
  const int r = queue(h);
  if (r >= 0) return true;
  std::string reason;
  if (r == -EIO) {
    // The driver's queue failed (vb2_queue_error): QBUF and DQBUF fail until the
    // stream is stopped, so restart it; only when that fails, reopen.
    ++counters_.io_errors;
    say(Level::kWarning, "VIDIOC_QBUF: input/output error (the driver's queue failed): restarting the stream");
    if (restart_stream(&reason)) {
      *why = options_.device + ": I/O error";
      return false;
    }
  }
  lost(r == -ENODEV      ? "the device is gone (ENODEV: unplugged?)"
       : !reason.empty() ? reason
                         : "VIDIOC_QBUF: " + errno_text(r));
  *why = options_.device + ": lost";
  return false;
}

bool Capture::reopen(std::string* why) {
  // Away (unplugged, or reopening after a stall): try again when the back-off says.
  const std::int64_t wait_us = next_reopen_us_ - now();
  if (wait_us > 0) {
    clock_.sleep_us(std::min<std::int64_t>(wait_us, us_of_ms(options_.poll_timeout_ms)));
    if (next_reopen_us_ - now() > 0) return false;
  }
  std::string reason;
  if (!start(&reason)) {
    *why = reason;
    if (reason != last_reopen_failure_) say(Level::kInfo, "not back yet: " + reason);
    last_reopen_failure_ = reason;
    next_reopen_us_ = now() + us_of_ms(reopen_delay_ms_);
    reopen_delay_ms_ = std::min(std::max(1, reopen_delay_ms_ * 2), options_.reopen_max_ms);
    return false;
  }
  last_reopen_failure_.clear();
  char line[160];
  std::snprintf(line, sizeof line, "back after %.1f s, streaming %s %dx%d again",
                static_cast<double>(now() - lost_since_us_) / 1e6, fourcc_name(negotiated_.fourcc).c_str(),
                negotiated_.width, negotiated_.height);
  say(Level::kNotice, line);
  return true;
}

bool Capture::stalled(std::string* why) {
  // Silence, whatever the driver says meanwhile (timeouts, EAGAIN): restart, then reopen.
  if (now() - last_frame_us_ < us_of_ms(options_.stall_ms)) return false;
  ++counters_.stalls;
  const std::string silent = "no frame for " + std::to_string(options_.stall_ms) + " ms";
  if (stalled_once_) {
    lost(silent + " after a stream restart");
  } else {
    say(Level::kWarning, silent + ": restarting the stream");
    std::string reason;
    if (!restart_stream(&reason)) lost(reason);
    stalled_once_ = true;
    last_frame_us_ = now();
  }
  *why = options_.device + ": " + silent;
  return true;
}

bool Capture::dequeue(v4l2_buffer* b, std::string* why) {
  int r = device_->poll(options_.poll_timeout_ms);
  if (r < 0) {
    ++counters_.interrupted;  // EINTR: a signal; the frame loop answers it and calls again
    return false;
  }
  if (r == 0) return false;
  for (int attempt = 0;; ++attempt) {
    *b = {};
    b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b->memory = V4L2_MEMORY_MMAP;
    r = device_->ioctl(VIDIOC_DQBUF, b);
    if (r != -EINTR || attempt + 1 >= kEintrRetries) break;
    ++counters_.interrupted;
  }
  if (r < 0) {
    dequeue_failed(r, *b, why);
    return false;
  }
  eio_in_a_row_ = 0;
  if (b->index >= static_cast<std::uint32_t>(buffer_count_)) {
    say(Level::kWarning,
        "VIDIOC_DQBUF gave buffer " + std::to_string(b->index) + " of " + std::to_string(buffer_count_));
    return false;
  }
  return true;
}

void Capture::dequeue_failed(int r, const v4l2_buffer& b, std::string* why) {
  if (r == -EINTR || r == -EAGAIN) {
    ++counters_.interrupted;  // poll said ready but nothing was: call again, without spinning
    clock_.sleep_us(kNotReadyPauseUs);
    return;
  }
  if (r == -ENODEV) {
    lost("the device is gone (ENODEV: unplugged?)");
    *why = options_.device + ": unplugged";
    return;
  }
  std::string reason;
  if (r == -EIO) {
    // The driver may or may not have dequeued the buffer; give it back when we can say which.
    ++counters_.io_errors;
    ++eio_in_a_row_;
    // (QBUF of one the driver still has fails with EINVAL, which is harmless.)
    if (b.index < static_cast<std::uint32_t>(buffer_count_)) queue(static_cast<int>(b.index));
    if (!said_eio_) say(Level::kWarning, "VIDIOC_DQBUF: input/output error; the buffer is re-queued (said once)");
    said_eio_ = true;
    if (eio_in_a_row_ >= kEioBeforeRestart) {
      eio_in_a_row_ = 0;
      say(Level::kWarning, std::to_string(kEioBeforeRestart) + " I/O errors in a row: restarting the stream");
      if (!restart_stream(&reason)) lost(reason);
    }
    *why = options_.device + ": I/O error";
    return;
  }
  // EINVAL / EPIPE: the stream is not running any more; start it again.
  say(Level::kWarning, "VIDIOC_DQBUF: " + errno_text(r) + ": restarting the stream");
  if (!restart_stream(&reason)) lost(reason);
  *why = options_.device + ": " + errno_text(r);
}

std::int64_t Capture::sequence_of(std::uint32_t driver_sequence) {
  // A gap is frames the driver dropped; ours runs on across restarts.
  if (!have_sequence_) {
    sequence_base_ = (last_sequence_ < 0 ? 0 : last_sequence_ + kSequenceStepAfterRestart) -
                     static_cast<std::int64_t>(driver_sequence);
    have_sequence_ = true;
  } else {
    const std::uint32_t step = driver_sequence - last_driver_sequence_;  // modulo 2^32: wraps are fine
    if (step == 0 || step > kSequenceBackwards) {
      sequence_base_ = last_sequence_ + 1 - static_cast<std::int64_t>(driver_sequence);  // went back: runs on
    } else {
      counters_.dropped += step - 1;
      sequence_base_ += (driver_sequence < last_driver_sequence_) ? (std::int64_t{1} << 32) : 0;
    }
  }
  last_driver_sequence_ = driver_sequence;
  return sequence_base_ + static_cast<std::int64_t>(driver_sequence);
}

bool Capture::skipped(const v4l2_buffer& b, std::int64_t sequence, std::string* why) {
  // Skipped buffers still move the sequence on, so the tracker sees the gap.
  const int index = static_cast<int>(b.index);
  if (b.flags & V4L2_BUF_FLAG_ERROR) {
    ++counters_.errors;
    last_sequence_ = sequence;
    queue(index);
    if (!said_error_) say(Level::kWarning, "a buffer flagged V4L2_BUF_FLAG_ERROR is skipped (said once; counted)");
    said_error_ = true;
    *why = options_.device + ": a corrupt frame skipped";
    return true;
  }
  if (b.bytesused < negotiated_.min_bytes || b.bytesused > buffers_[index].length) {
    ++counters_.short_frames;
    last_sequence_ = sequence;
    queue(index);
    if (!said_short_)
      say(Level::kWarning, "a frame of " + std::to_string(b.bytesused) + " bytes (a " +
                               fourcc_name(negotiated_.fourcc) + " frame needs " +
                               std::to_string(negotiated_.min_bytes) + ") is skipped (said once; counted)");
    said_short_ = true;
    *why = options_.device + ": a short frame skipped";
    return true;
  }
  return false;
}

std::int64_t Capture::timestamp_of(const v4l2_buffer& b) {
  // The driver's when they are CLOCK_MONOTONIC and sane, else the dequeue time.
  const std::int64_t t_now = now();
  std::int64_t ts = static_cast<std::int64_t>(b.timestamp.tv_sec) * 1000000 + b.timestamp.tv_usec;
  const bool monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  if (!monotonic || ts > t_now + kTimestampAheadUs || ts < t_now - kTimestampBehindUs) {
    ++counters_.restamped;
    if (!said_restamp_)
      say(Level::kWarning, std::string("buffer timestamps are ") +
                               (monotonic ? "far from CLOCK_MONOTONIC now" : "not CLOCK_MONOTONIC") +
                               ": frames are stamped when dequeued (said once; counted)");
    said_restamp_ = true;
    ts = t_now;
  }
  if (ts <= last_timestamp_us_) {
    ++counters_.out_of_order;
    ts = last_timestamp_us_ + 1;
  }
  last_timestamp_us_ = ts;
  return ts;
}

void Capture::deliver(const v4l2_buffer& b, std::int64_t sequence, std::int64_t ts, CapturedFrame* out) {
  const int index = static_cast<int>(b.index);
  const auto* data = static_cast<const std::uint8_t*>(buffers_[index].address);
  *out = CapturedFrame{};
  out->format = pixel_format_of(negotiated_.fourcc);
  out->data = data;
  out->size_bytes = b.bytesused;
  out->width = negotiated_.width;
  out->height = negotiated_.height;
  out->stride_bytes = static_cast<std::ptrdiff_t>(negotiated_.bytesperline);
  if (negotiated_.fourcc == V4L2_PIX_FMT_NV12) {
    out->uv_data =
        data + static_cast<std::size_t>(negotiated_.bytesperline) * static_cast<std::size_t>(negotiated_.height);
    out->uv_stride_bytes = out->stride_bytes;
  }
  out->sequence = sequence;
  out->timestamp_us = ts;
  held_ = index;
  ++counters_.frames;
}

void Capture::stats_json(char* buf, std::size_t size) const {
  const Negotiated& n = negotiated_;
  const CaptureCounters& c = counters_;
  std::snprintf(
      buf, size,
      "\"capture\":{\"device\":\"%s\",\"streaming\":%s,\"format\":\"%s\",\"width\":%d,\"height\":%d,"
      "\"bytesperline\":%u,\"sizeimage\":%u,\"buffers\":%d,\"fps\":%.2f,\"frames\":%lld,\"dropped\":%lld,"
      "\"errors\":%lld,\"short\":%lld,\"io_errors\":%lld,\"interrupted\":%lld,\"stalls\":%lld,"
      "\"reopens\":%lld,\"restamped\":%lld,\"out_of_order\":%lld}",
      device_json_.c_str(), open_ ? "true" : "false", fourcc_name(n.fourcc).c_str(), n.width, n.height, n.bytesperline,
      n.sizeimage, n.buffers, n.fps, static_cast<long long>(c.frames), static_cast<long long>(c.dropped),
      static_cast<long long>(c.errors), static_cast<long long>(c.short_frames), static_cast<long long>(c.io_errors),
      static_cast<long long>(c.interrupted), static_cast<long long>(c.stalls), static_cast<long long>(c.reopens),
      static_cast<long long>(c.restamped), static_cast<long long>(c.out_of_order));
}

}  // namespace mn::daemon::v4l2
