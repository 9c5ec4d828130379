// SPDX-License-Identifier: Apache-2.0
// The daemon's soak, as the kiosk's requirement states it: "30 minutes of frames (54,000 at 30 fps) replayed as
// fast as possible with clients attached: zero allocations in the per-frame path after
// warm-up, flat RSS, flat fd count, seq without gaps for a reading client". In process, so
// that allocations can be counted: the daemon's own pieces (the C API's tracker, its
// message callback into mn::daemon::PoseServer on a Unix socket and a TCP port) with three
// clients: one reading everything (checking seq, on a thread whose loop must not allocate
// either), one reading slowly, one never reading. The frames are 60 of `synth upper-body`
// held in memory and pushed back and forth (0..59, 58..1, 0..59, ...) so that the motion
// stays continuous and the user is never lost; the model is acquired from them once.
//
// This binary replaces malloc, calloc, realloc, free, the aligned allocators (OpenCV takes
// its buffers from posix_memalign) and every operator new with versions that count while a
// thread_local flag is set: set on the pushing thread around each mn_tracker_push_frame
// (the broadcast to the server's queues happens inside it), and on the reader's thread.
// Under AddressSanitizer the sanitizer owns malloc, so only operator new is counted.
#include <gtest/gtest.h>
#include <malloc.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.h"
#include "config.h"
#include "marionette/marionette.h"
#include "pose_server.h"
#include "socket_client.h"

// The replaced operator delete frees what the replaced operator new took from malloc:
// matched by construction, which GCC's heuristic cannot see.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
thread_local bool t_counting = false;  // constant-initialised: reading it never allocates
thread_local long t_allocations = 0;
void note() {
  if (t_counting) ++t_allocations;
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define MN_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MN_COUNT_MALLOC 0
#endif
#endif
#ifndef MN_COUNT_MALLOC
#define MN_COUNT_MALLOC 1
#endif

#if MN_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
void* valloc(std::size_t n) {
  note();
  return __libc_memalign(static_cast<std::size_t>(sysconf(_SC_PAGESIZE)), n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  note();
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
// operator new below counts itself; its malloc must not count a second time.
static void* uncounted_malloc(std::size_t n) { return __libc_malloc(n); }
static void* uncounted_aligned(std::size_t a, std::size_t n) { return __libc_memalign(a, n); }
#else
static void* uncounted_malloc(std::size_t n) { return std::malloc(n); }
static void* uncounted_aligned(std::size_t a, std::size_t n) { return std::aligned_alloc(a, (n + a - 1) / a * a); }
#endif

void* operator new(std::size_t n) {
  note();
  if (void* p = uncounted_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return uncounted_malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return operator new(n, std::nothrow); }
void* operator new(std::size_t n, std::align_val_t a) {
  note();
  if (void* p = uncounted_aligned(static_cast<std::size_t>(a), n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace mn::testing {
namespace {

namespace fs = std::filesystem;

constexpr long kFrames = 54000;  // 30 minutes at 30 fps
constexpr long kWarmup = 300;
constexpr int kWindow = 60;  // frames in memory

long VmRssKib() {
  const std::string status = read_file("/proc/self/status");
  const std::size_t at = status.find("VmRSS:");
  return at == std::string::npos ? -1 : std::atol(status.c_str() + at + 6);
}

int FdCount() {
  int n = 0;
  for (const auto& e : fs::directory_iterator("/proc/self/fd")) n += e.is_symlink() ? 1 : 0;
  return n;  // (the iterator's own fd is counted every time alike)
}

// A client on a thread of its own, with every buffer fixed before it starts: it reads
// the stream (all of it as fast as it comes, or `chunk` bytes every `pause_ms`) and
// checks each pose's seq and state without allocating. Its thread counts allocations too.
class StreamReader {
 public:
  StreamReader(int fd, std::size_t chunk, int pause_ms) : fd_(fd), chunk_(chunk), pause_ms_(pause_ms) {
    buf_.assign(std::size_t{1} << 20, '\0');  // touched now: RSS does not grow as it fills
    thread_ = std::thread([this] { Loop(); });
  }
  ~StreamReader() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    close(fd_);
  }
  long lines() const { return lines_.load(); }
  long poses() const { return poses_.load(); }
  long first_seq() const { return first_seq_.load(); }
  long last_seq() const { return last_seq_.load(); }
  long gaps() const { return gaps_.load(); }
  long lost() const { return lost_.load(); }
  long other_states() const { return other_states_.load(); }
  long allocations() const { return allocations_.load(); }
  bool failed() const { return failed_.load(); }
  double min_confidence() const { return min_confidence_.load(); }

 private:
  void Line(const char* p, std::size_t n) {
    ++lines_;
    static constexpr char kPose[] = "{\"type\":\"pose\",\"seq\":";
    static constexpr char kState[] = "{\"type\":\"state\"";
    if (n > sizeof kPose - 1 && std::memcmp(p, kPose, sizeof kPose - 1) == 0) {
      const long seq = std::strtol(p + sizeof kPose - 1, nullptr, 10);
      if (poses_ == 0)
        first_seq_ = seq;
      else if (seq != last_seq_ + 1)
        ++gaps_;
      last_seq_ = seq;
      ++poses_;
      if (memmem(p, n, "\"state\":\"tracking\"", 18) == nullptr) ++lost_;
      if (const char* c = static_cast<const char*>(memmem(p, n, "\"confidence\":", 13)))
        min_confidence_ = std::min(min_confidence_.load(), std::strtod(c + 13, nullptr));
    } else if (n > sizeof kState - 1 && std::memcmp(p, kState, sizeof kState - 1) == 0) {
      // The greeting's state is `tracking`; any other one is news.
      if (memmem(p, n, "\"state\":\"tracking\"", 18) == nullptr) ++other_states_;
    }
  }
  void Loop() {
    t_counting = true;  // from here on the loop must not allocate
    std::size_t len = 0;
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = recv(fd_, buf_.data() + len, std::min(chunk_, buf_.size() - len), 0);
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) break;
      len += static_cast<std::size_t>(n);
      std::size_t start = 0;
      while (const char* nl = static_cast<const char*>(std::memchr(buf_.data() + start, '\n', len - start))) {
        const std::size_t end = static_cast<std::size_t>(nl - buf_.data());
        Line(buf_.data() + start, end - start);
        start = end + 1;
      }
      std::memmove(buf_.data(), buf_.data() + start, len - start);
      len -= start;
      if (len == buf_.size()) {  // a line longer than 1 MiB: not the pose stream
        failed_ = true;
        break;
      }
      allocations_ = t_allocations;
      if (pause_ms_ > 0) {
        const timespec pause{0, pause_ms_ * 1000000L};
        nanosleep(&pause, nullptr);  // a slow client is the point here, not a wait for something
      }
    }
    t_counting = false;
  }

  int fd_;
  std::size_t chunk_;
  int pause_ms_;
  std::vector<char> buf_;
  std::atomic<long> lines_{0}, poses_{0}, first_seq_{-1}, last_seq_{-1}, gaps_{0}, lost_{0}, other_states_{0};
  std::atomic<long> allocations_{0};
  std::atomic<double> min_confidence_{1.0};
  std::atomic<bool> failed_{false}, stop_{false};
  std::thread thread_;
};

// Polls `done` until it holds or `timeout_ms` passes.
template <typename F>
bool WaitUntil(F done, int timeout_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

std::int64_t MonotonicUs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

TEST(DaemonSoak, FiftyFourThousandFramesWithClientsAttached) {
  // The counter itself must see an allocation when there is one, on every path used.
  {
    volatile std::size_t size = 16;
    t_counting = true;
    {
      std::vector<int> probe(size);
      volatile int* keep = probe.data();  // the allocation must happen, not be elided
      keep[0] = 1;
    }
    t_counting = false;
    ASSERT_EQ(t_allocations, 1) << "the counting operator new is not in use";
    // ... and the shared libraries' allocations too: OpenCV's pixel buffers (posix_memalign,
    // once its first call has read its settings) and the C API's own (operator new).
    cv::fastFree(cv::fastMalloc(size));
    t_allocations = 0;
    t_counting = true;
    cv::fastFree(cv::fastMalloc(size));
    t_counting = false;
    ASSERT_EQ(t_allocations, MN_COUNT_MALLOC) << "OpenCV's allocations are not counted";
    t_allocations = 0;
  }

  // The recording: 60 frames of upper-body and the model acquired from them.
  TempDir dir("daemon_soak");
  const RunResult synth = run_marionette({"synth", "upper-body", "--out", dir / "rec", "--frames", "60"});
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const RunResult acq = run_marionette({"acquire", dir / "rec", "--out", dir / "model.json", "--quiet"});
  ASSERT_EQ(acq.exit_code, 0) << acq.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "rec/frames")) names.push_back(e.path().string());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), static_cast<std::size_t>(kWindow));
  std::vector<cv::Mat> frames;
  for (const std::string& n : names) {
    frames.push_back(cv::imread(n, cv::IMREAD_COLOR));
    ASSERT_EQ(frames.back().cols, 640) << n;
    ASSERT_EQ(frames.back().rows, 480) << n;
    ASSERT_TRUE(frames.back().isContinuous());
  }
  const int ref = nlohmann::json::parse(read_file(dir / "model.json")).value("reference_frame", 0);
  ASSERT_GE(ref, 0);
  ASSERT_LT(ref, kWindow);

  // The tracker, as the daemon makes it, recorded input blocking rather than dropping.
  mn_config mc;
  mn_config_init(&mc);
  mc.width = 640;
  mc.height = 480;
  mc.ring_policy = MN_RING_BLOCK;
  mn_tracker* tracker = nullptr;
  t_counting = true;
  const mn_status created = mn_tracker_create(&mc, nullptr, 0, &tracker);
  t_counting = false;
  ASSERT_EQ(created, MN_OK);
  ASSERT_GT(t_allocations, 0) << "libmarionette's allocations are not counted";
  t_allocations = 0;
  std::unique_ptr<mn_tracker, void (*)(mn_tracker*)> tracker_owner(tracker, mn_tracker_destroy);

  // The pose server: the reader gets an 8 MiB queue (about 40 s of poses at this rate:
  // a descheduled reader must not lose any), the later clients 64 KiB.
  daemon::ServerOptions so;
  for (const std::string& text : {"unix:" + (dir / "s.sock"), std::string("tcp:127.0.0.1:0")}) {
    daemon::ListenAddress a;
    std::string why;
    ASSERT_TRUE(daemon::parse_listen(text, &a, &why)) << why;
    so.listen.push_back(a);
  }
  so.max_clients = 8;
  so.queue_bytes = std::size_t{8} << 20;
  daemon::PoseServer server;
  std::string why;
  ASSERT_TRUE(server.start(so, &why)) << why;
  int port = -1;
  for (const std::string& e : server.endpoints())
    if (e.rfind("tcp:", 0) == 0) port = std::atoi(e.c_str() + e.rfind(':') + 1);
  ASSERT_GT(port, 0);
  ASSERT_EQ(mn_tracker_set_message_callback(
                tracker,
                [](void* user, const char* line, std::size_t n) {
                  static_cast<daemon::PoseServer*>(user)->broadcast(line, n);
                },
                &server),
            MN_OK);
  char reason[512] = "";
  ASSERT_EQ(mn_tracker_load_model(tracker, (dir / "model.json").c_str(), reason, sizeof reason), MN_OK) << reason;

  // The clients: greeted (hello, model, state) before the first frame.
  StreamReader reader(ConnectUnix(dir / "s.sock"), std::size_t{1} << 20, 0);
  ASSERT_TRUE(WaitUntil([&] { return reader.lines() >= 3; }, 10000)) << "no greeting";
  server.set_limits(8, 64 * 1024);
  // The slow one on the Unix socket, whose small kernel buffer lets its gaps show within
  // seconds (TCP's buffers would hold minutes of poses); the stalled one on TCP.
  StreamReader slow(ConnectUnix(dir / "s.sock"), 1024, 50);  // about 20 KiB/s: far behind
  const int stalled = ConnectTcp(port);
  ASSERT_GE(stalled, 0);
  ASSERT_TRUE(WaitUntil([&] { return server.stats().clients == 3; }, 10000));

  // 54,000 frames back and forth over the 60, from the model's reference frame on.
  long warmup_allocations = 0, allocations = 0, rss_warm = 0, not_tracking = 0;
  int fds_warm = 0;
  mn_status_info st{};
  st.struct_size = sizeof st;
  const std::int64_t t0 = MonotonicUs();
  std::int64_t t_warm = t0;
  for (long i = 0; i < kFrames; ++i) {
    const long k = (ref + i) % (2 * kWindow - 2);
    const cv::Mat& m = frames[static_cast<std::size_t>(k < kWindow ? k : 2 * kWindow - 2 - k)];
    mn_frame f{};
    f.struct_size = sizeof f;
    f.format = MN_PIXEL_BGR24;
    f.data = m.data;
    f.size_bytes = m.step * static_cast<std::size_t>(m.rows);
    f.width = m.cols;
    f.height = m.rows;
    f.stride_bytes = static_cast<std::ptrdiff_t>(m.step);
    f.sequence = i;
    f.timestamp_us = t0 + i * 33333;  // stamped as a 30 fps camera would
    t_counting = true;
    const mn_status s = mn_tracker_push_frame(tracker, &f);
    t_counting = false;
    ASSERT_EQ(s, MN_OK) << "frame " << i;
    if (i + 1 == kWarmup) {
      warmup_allocations = t_allocations;
      t_allocations = 0;
      rss_warm = VmRssKib();
      fds_warm = FdCount();
      t_warm = MonotonicUs();
    }
    if (i % 100 == 0) {
      ASSERT_EQ(mn_tracker_status(tracker, &st), MN_OK);
      if (st.state != MN_STATE_TRACKING) ++not_tracking;
    }
    if ((i + 1) % 6000 == 0)
      std::printf("  %ld frames, %.1f s, the reader at seq %ld\n", i + 1, static_cast<double>(MonotonicUs() - t0) / 1e6,
                  reader.last_seq());
  }
  const std::int64_t t_end = MonotonicUs();
  allocations = t_allocations;
  ASSERT_EQ(mn_tracker_status(tracker, &st), MN_OK);

  // Every pose reaches the reader; then the figures, with every client still attached.
  EXPECT_TRUE(WaitUntil([&] { return reader.last_seq() == kFrames - 1 || reader.failed(); }, 60000));
  const long rss_end = VmRssKib();
  const int fds_end = FdCount();
  const daemon::ServerStats ss = server.stats();
  const double seconds = static_cast<double>(t_end - t0) / 1e6;
  std::printf(
      "soak: %ld frames in %.1f s (%.1f fps; %.1f fps after warm-up), state %s, %ld poses emitted\n"
      "      allocations: %ld in the %ld warm-up frames, %ld after (pushing thread), %ld in the reader's loop\n"
      "      VmRSS %ld KiB after warm-up, %ld KiB at the end (%+ld KiB); fds %d -> %d\n"
      "      reader: %ld poses, seq %ld..%ld, %ld gaps, %ld not tracking, min confidence %.3f\n"
      "      slow client: %ld poses, %ld gaps; server: %d clients, %ld messages dropped for slow clients\n",
      kFrames, seconds, static_cast<double>(kFrames) / seconds,
      static_cast<double>(kFrames - kWarmup) / (static_cast<double>(t_end - t_warm) / 1e6), mn_state_str(st.state),
      static_cast<long>(st.poses_emitted), warmup_allocations, kWarmup, allocations, reader.allocations(), rss_warm,
      rss_end, rss_end - rss_warm, fds_warm, fds_end, reader.poses(), reader.first_seq(), reader.last_seq(),
      reader.gaps(), reader.lost(), reader.min_confidence(), slow.poses(), slow.gaps(), ss.clients,
      ss.dropped_messages);

  EXPECT_EQ(allocations, 0) << "heap allocations in the per-frame path after warm-up";
  EXPECT_LE(std::labs(rss_end - rss_warm), 2048) << "RSS moved by more than 2 MiB";
  EXPECT_EQ(fds_end, fds_warm);
  EXPECT_EQ(st.state, MN_STATE_TRACKING);
  EXPECT_EQ(not_tracking, 0) << "the tracker left TRACKING";
  EXPECT_EQ(st.poses_emitted, kFrames);
  EXPECT_FALSE(reader.failed());
  EXPECT_EQ(reader.first_seq(), 0);
  EXPECT_EQ(reader.last_seq(), kFrames - 1);
  EXPECT_EQ(reader.poses(), kFrames);
  EXPECT_EQ(reader.gaps(), 0);
  EXPECT_EQ(reader.lost(), 0) << "poses that are not `tracking`";
  EXPECT_EQ(reader.other_states(), 0) << "state messages other than tracking";
  EXPECT_EQ(ss.clients, 3);
  EXPECT_GT(slow.poses(), 0);
  EXPECT_GT(slow.gaps(), 0) << "the slow client lost nothing: it was not slow";
  EXPECT_GT(ss.dropped_messages, 0) << "the slow and stalled clients lost nothing: they were not slow";

  EXPECT_EQ(reader.allocations(), 0) << "the reader's loop allocated";
  server.stop();  // the clients see the end of the stream; their threads end
  close(stalled);
}

}  // namespace
}  // namespace mn::testing
