// SPDX-License-Identifier: Apache-2.0
// marionetted against the clients a kiosk really gets (docs/design.md, "How it is tested":
// sockets are tested with real clients, slow, malformed, many at once, disconnecting).
// Real daemon processes replay a generated recording, real sockets, raw clients written
// here: a client that never reads, 64 clients at once and a 65th refused, garbage, binary
// and over-long lines, a flood of them, a command on TCP or from another user, clients
// that vanish mid-message hundreds of times, and a valid recalibrate. Each time it must keep
// serving gapless poses at its frame rate (within 10% of a run without clients), answer
// every bad line with an error line, and give back every fd and its memory: a kiosk has
// no one to restart it.
#include <fcntl.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <pwd.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "cli_runner.h"
#include "socket_client.h"

extern char** environ;

namespace mn::testing {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kFrames = 300;
// How long a whole run may take before a wait gives up: a guard against a hang, not a
// bound on speed (300 frames take about 5 s on an idle machine, 35 s at load average 15).
constexpr int kRunDeadlineMs = 180000;

// ------------------------------------------------------------------ the recording

struct Recording {
  std::string seq, model;
};

// `synth upper-body` (300 frames) and the model acquired from its first 60, so that every
// daemon here skips calibration (--model) and its frame rate is the tracking rate. Made
// once per build rather than once per process: CTest runs each TEST in a process of its
// own, and rendering plus acquiring takes 15-25 s on 2 cores. It lives under the build
// tree, is remade whenever the marionette binary changes, and is made under a lock so
// that parallel CTest jobs share it.
const Recording& TheRecording() {
  static const Recording r = [] {
    const std::string bin = std::string(MN_BIN_DIR) + "/marionette";
    const std::string root = std::string(MN_BIN_DIR) + "/../test_data/daemon_fault_test";
    struct stat st {};
    if (stat(bin.c_str(), &st) != 0) throw std::runtime_error(bin + ": not built");
    const std::string stamp = std::to_string(st.st_mtim.tv_sec) + "." + std::to_string(st.st_mtim.tv_nsec) + " " +
                              std::to_string(st.st_size) + " " + std::to_string(kFrames) + "\n";
    fs::create_directories(fs::path(root).parent_path());
    const int lock = open((root + ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (lock < 0 || flock(lock, LOCK_EX) != 0) throw std::runtime_error(root + ".lock: cannot lock");
    std::string error;
    if (read_file(root + "/stamp") != stamp) {
      const std::string tmp = root + ".tmp";
      std::error_code ec;
      fs::remove_all(root, ec);
      fs::remove_all(tmp, ec);
      const RunResult s = run_marionette({"synth", "upper-body", "--out", tmp, "--frames", std::to_string(kFrames)});
      const RunResult a =
          s.exit_code == 0 ? run_marionette({"acquire", tmp, "--out", tmp + "/model.json", "--quiet"}) : RunResult{};
      if (s.exit_code != 0)
        error = "synth failed: " + s.err;
      else if (a.exit_code != 0)
        error = "acquire failed: " + a.err;
      else {
        write_file(tmp + "/stamp", stamp);
        fs::rename(tmp, root);
      }
    }
    flock(lock, LOCK_UN);
    close(lock);
    if (!error.empty()) throw std::runtime_error(error);
    return Recording{root, root + "/model.json"};
  }();
  return r;
}

// ------------------------------------------------------------------ the daemon

// One marionetted process, its stderr (the log) in a file.
class Daemon {
 public:
  Daemon(const std::string& dir, const std::vector<std::string>& args) : log_(dir + "/daemon.log") {
    const std::string bin = std::string(MN_BIN_DIR) + "/marionetted";
    std::vector<char*> argv{const_cast<char*>(bin.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, bin.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Daemon() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  pid_t pid() const { return pid_; }
  std::string Log() const { return read_file(log_); }

  bool Running() {
    if (pid_ <= 0 || exited_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    return !exited_;
  }

  // Waits for a whole log line containing `needle`; returns that line, "" on timeout or exit.
  std::string WaitLog(const std::string& needle, int timeout_ms = kRunDeadlineMs) {
    const auto until = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      const bool running = Running();
      const std::string log = Log();
      const std::size_t at = log.find(needle);
      const std::size_t end = at == std::string::npos ? at : log.find('\n', at);
      if (end != std::string::npos) {
        const std::size_t nl = log.rfind('\n', at), from = nl == std::string::npos ? 0 : nl + 1;
        return log.substr(from, end - from);
      }
      if (!running || Clock::now() > until) return "";
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  int TcpPort() {
    const std::string line = WaitLog("listening on tcp:127.0.0.1:");
    const std::size_t colon = line.rfind(':');
    return line.empty() ? -1 : std::atoi(line.c_str() + colon + 1);
  }

  // The exit status, or -1 after killing it when it has not exited within `timeout_ms`.
  int Wait(int timeout_ms) {
    const auto until = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (Running()) {
      if (Clock::now() > until) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        exited_ = true;
        return exit_code_ = -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exit_code_;
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
};

std::vector<std::string> DaemonArgs(const std::string& sock, bool fast, std::vector<std::string> extra) {
  std::vector<std::string> a = {"--source",
                                "replay:" + TheRecording().seq + (fast ? "@fast" : ""),
                                "--listen",
                                "unix:" + sock,
                                "--listen",
                                "tcp:127.0.0.1:0",
                                "--model",
                                TheRecording().model,
                                "--pipeline.smooth=false"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// "stopped: 300 frames in 5.08 s (59.1 fps), ..." -> frames and fps.
bool ParseStopped(const std::string& log, long* frames, double* fps) {
  const std::size_t at = log.find("stopped: ");
  double seconds = 0;
  return at != std::string::npos &&
         std::sscanf(log.c_str() + at, "stopped: %ld frames in %lf s (%lf fps)", frames, &seconds, fps) == 3;
}

long VmRssKib(pid_t pid) {
  const std::string status = read_file("/proc/" + std::to_string(pid) + "/status");
  const std::size_t at = status.find("VmRSS:");
  return at == std::string::npos ? -1 : std::atol(status.c_str() + at + 6);
}

// The daemon's open fds, but for the recording's frame files (the replay source opens
// each frame for a moment, which is not a leak).
int FdCount(pid_t pid) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::error_code lec;
    const std::string target = fs::read_symlink(e.path(), lec).string();
    if (!lec && target.rfind(TheRecording().seq, 0) != 0) ++n;  // (an fd closed meanwhile is not counted)
  }
  return ec ? -1 : n;
}

// ------------------------------------------------------------------ clients

bool SendAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n <= 0) return false;
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

// A pose-stream client. With `reading`, a thread of its own reads every line as it
// comes; without, it never reads until Drain() (a stalled client).
class Client {
 public:
  using Lines = std::vector<std::string>;
  Client(int fd, bool reading) : fd_(fd) {
    if (reading && fd_ >= 0) thread_ = std::thread([this] { Loop(); });
  }
  ~Client() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) close(fd_);
  }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  bool ok() const { return fd_ >= 0; }
  bool Send(std::string_view bytes) { return SendAll(fd_, bytes); }

  // Waits until `pred` holds for the lines so far (and whether the stream ended).
  bool WaitFor(const std::function<bool(const Lines&, bool eof)>& pred, int timeout_ms = kRunDeadlineMs) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return pred(lines_, eof_); });
  }
  bool WaitEof(int timeout_ms = kRunDeadlineMs) {
    return WaitFor([](const Lines&, bool eof) { return eof; }, timeout_ms);
  }
  Lines lines() const {
    std::lock_guard<std::mutex> lock(mu_);
    return lines_;
  }
  // When each pose line arrived.
  std::vector<Clock::time_point> pose_times() const {
    std::lock_guard<std::mutex> lock(mu_);
    return pose_times_;
  }
  // A stalled client, at last: reads whatever is left until the daemon closes the stream.
  void Drain(int timeout_ms) {
    const auto until = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (!ReadSome(100) && Clock::now() < until) {
    }
  }

 private:
  // One poll and read; true when the stream ended.
  bool ReadSome(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return false;
    char buf[65536];
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) return false;
    if (n <= 0) {
      std::lock_guard<std::mutex> lock(mu_);
      eof_ = true;
      cv_.notify_all();
      return true;
    }
    pending_.append(buf, static_cast<std::size_t>(n));
    std::lock_guard<std::mutex> lock(mu_);
    std::size_t start = 0, nl;
    const auto now = Clock::now();
    while ((nl = pending_.find('\n', start)) != std::string::npos) {
      lines_.push_back(pending_.substr(start, nl - start));
      if (lines_.back().rfind("{\"type\":\"pose\"", 0) == 0) pose_times_.push_back(now);
      start = nl + 1;
    }
    pending_.erase(0, start);
    cv_.notify_all();
    return false;
  }
  void Loop() {
    while (!stop_ && !ReadSome(50)) {
    }
  }

  int fd_;
  std::string pending_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  Lines lines_;
  std::vector<Clock::time_point> pose_times_;
  bool eof_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Many pose-stream clients read by one thread polling them all: what 64 clients cost the
// machine is then their sockets' work, not 64 test threads waking at every pose.
class ClientGroup {
 public:
  using All = std::vector<Client::Lines>;
  explicit ClientGroup(std::vector<int> fds)
      : fds_(std::move(fds)), pending_(fds_.size()), lines_(fds_.size()), eof_(fds_.size(), 0) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~ClientGroup() {
    stop_ = true;
    thread_.join();
    for (int fd : fds_)
      if (fd >= 0) close(fd);
  }
  ClientGroup(const ClientGroup&) = delete;
  ClientGroup& operator=(const ClientGroup&) = delete;

  bool all_connected() const {
    return std::all_of(fds_.begin(), fds_.end(), [](int fd) { return fd >= 0; });
  }
  // Waits until `pred` holds for every client (its lines, whether its stream ended).
  bool WaitForEach(const std::function<bool(const Client::Lines&, bool eof)>& pred, int timeout_ms = kRunDeadlineMs) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] {
      for (std::size_t i = 0; i < lines_.size(); ++i)
        if (!pred(lines_[i], eof_[i] != 0)) return false;
      return true;
    });
  }
  All lines() const {
    std::lock_guard<std::mutex> lock(mu_);
    return lines_;
  }

 private:
  void Loop() {
    std::vector<pollfd> p;
    std::vector<std::size_t> which;
    std::vector<char> buf(65536);
    while (!stop_) {
      p.clear();
      which.clear();
      {
        std::lock_guard<std::mutex> lock(mu_);
        for (std::size_t i = 0; i < fds_.size(); ++i)
          if (fds_[i] >= 0 && !eof_[i]) {
            p.push_back({fds_[i], POLLIN, 0});
            which.push_back(i);
          }
      }
      if (p.empty()) break;
      if (poll(p.data(), p.size(), 50) <= 0) continue;
      std::lock_guard<std::mutex> lock(mu_);
      for (std::size_t k = 0; k < p.size(); ++k) {
        if (!(p[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const std::size_t i = which[k];
        const ssize_t n = recv(fds_[i], buf.data(), buf.size(), MSG_DONTWAIT);
        if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (n <= 0) {
          eof_[i] = 1;
          continue;
        }
        std::string& pending = pending_[i];
        pending.append(buf.data(), static_cast<std::size_t>(n));
        std::size_t start = 0, nl;
        while ((nl = pending.find('\n', start)) != std::string::npos) {
          lines_[i].push_back(pending.substr(start, nl - start));
          start = nl + 1;
        }
        pending.erase(0, start);
      }
      cv_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mu_);
    std::fill(eof_.begin(), eof_.end(), 1);
    cv_.notify_all();
  }

  std::vector<int> fds_;
  std::vector<std::string> pending_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  All lines_;
  std::vector<char> eof_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// What a client's lines say.
struct Stream {
  int hello = 0, model = 0, invalid = 0;
  long poses = 0, first_seq = -1, last_seq = -1, gaps = 0;
  long max_stats_dropped = -1;
  std::vector<std::string> types, states, errors, acks;
  std::vector<std::size_t> state_at;  // each state's index in `types`
};

Stream Summarize(const Client::Lines& lines) {
  Stream s;
  for (const std::string& line : lines) {
    const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("type") || !j["type"].is_string()) {
      ++s.invalid;
      s.types.push_back("?");
      continue;
    }
    const std::string type = j["type"];
    s.types.push_back(type);
    if (type == "hello") ++s.hello;
    if (type == "model") ++s.model;
    if (type == "state") {
      s.states.push_back(j.value("state", "?"));
      s.state_at.push_back(s.types.size() - 1);
    }
    if (type == "error") s.errors.push_back(j.value("error", "?"));
    if (type == "ack") s.acks.push_back(j.value("cmd", "?"));
    if (type == "stats") s.max_stats_dropped = std::max(s.max_stats_dropped, j.value("dropped_messages", -1L));
    if (type == "pose") {
      const long seq = j.value("seq", -1L);
      if (s.poses > 0 && seq != s.last_seq + 1) ++s.gaps;
      if (s.poses == 0) s.first_seq = seq;
      s.last_seq = seq;
      ++s.poses;
    }
  }
  return s;
}

long CountType(const Client::Lines& lines, std::string_view type) {
  const std::string prefix = "{\"type\":\"" + std::string(type) + "\"";
  return std::count_if(lines.begin(), lines.end(), [&](const std::string& l) { return l.rfind(prefix, 0) == 0; });
}

// Every pose of the recording (played `poses / kFrames` times), in order, once: what a
// client connected before the first frame and keeping up must see.
void ExpectWholeStream(const Client::Lines& lines, const std::string& who, long poses = kFrames) {
  const Stream s = Summarize(lines);
  EXPECT_EQ(s.invalid, 0) << who << ": lines that are not pose-stream JSON";
  EXPECT_EQ(s.hello, 1) << who;
  EXPECT_EQ(s.model, 1) << who;
  ASSERT_GE(s.types.size(), 3u) << who;
  EXPECT_EQ(s.types[0], "hello") << who;
  EXPECT_EQ(s.types[1], "model") << who;
  EXPECT_EQ(s.types[2], "state") << who;
  EXPECT_EQ(s.poses, poses) << who;
  EXPECT_EQ(s.first_seq, 0) << who;
  EXPECT_EQ(s.gaps, 0) << who << ": seq has gaps";
}

// The daemon ran the whole recording and exited 0 by itself; returns its fps.
double ExpectCleanEnd(Daemon& d, const std::string& what) {
  EXPECT_EQ(d.Wait(kRunDeadlineMs), 0) << what << "\n" << d.Log();
  long frames = 0;
  double fps = 0;
  EXPECT_TRUE(ParseStopped(d.Log(), &frames, &fps)) << d.Log();
  EXPECT_EQ(frames, kFrames) << what;
  return fps;
}

// A run with no client at all: the frame rate to compare against.
double BaselineFps(const TempDir& dir) {
  Daemon d(dir.path(), DaemonArgs(dir / "d.sock", true, {}));
  return ExpectCleanEnd(d, "baseline run");
}

// The machine is noisy (2 cores, shared with other jobs: one run's fps moves by 10-20%),
// so the runs are interleaved in rounds (a run without clients, then one with them) and
// each round gives a ratio: a burst of load that spans a round hits both of its runs
// alike. The verdict is the median ratio of at least 3 rounds, and more, up to 5, only
// while the median is not yet within 10%. (Comparing the best run of each side was not
// robust: one lucky run without clients, before a burst of load, outran every later run
// of both sides, 90.9 fps against 74-77, and failed a CI run whose other rounds were
// within 4%.) A stalled client that held the loop up would lower every round's ratio.
void ExpectFpsWithin10Percent(const TempDir& dir, const std::function<double()>& loaded_run) {
  std::vector<double> ratios;
  double median = 0;
  for (int round = 0; round < 5; ++round) {
    const double b = BaselineFps(dir), l = loaded_run();
    ratios.push_back(b > 0 ? l / b : 0.0);
    std::printf("round %d: %.1f fps without clients, %.1f fps with them (%.1f%%)\n", round + 1, b, l,
                100.0 * ratios.back());
    std::vector<double> sorted = ratios;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t n = sorted.size();
    median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    if (n >= 3 && median >= 0.9) break;
  }
  std::printf("median of %zu rounds: the clients' runs at %.1f%% of the runs without\n", ratios.size(), 100.0 * median);
  EXPECT_GE(median, 0.9) << "the clients slowed the frame loop by more than 10%";
}

bool HasPose(const Client::Lines& lines, bool) { return CountType(lines, "pose") > 0; }
bool HasHello(const Client::Lines& lines, bool) { return CountType(lines, "hello") > 0; }

// ------------------------------------------------------------------ the cases

// A client that connects and never reads, with a 16 KiB queue: the daemon drops its
// oldest messages (counted in stats), and neither the frame loop nor a reading client
// notices. The reading client connects first with a 1 MiB queue (the config file's);
// then the file says 16 KiB and SIGHUP applies it to clients still to come (the daemon
// answers SIGHUP while it waits for its clients, before the first frame).
TEST(DaemonFault, StalledClientNeitherSlowsNorStarvesOthers) {
  TempDir dir("daemon_stall");
  const std::string conf = dir / "marionetted.conf";
  auto stalled_run = [&]() -> double {
    write_file(conf, "[server]\nclient_queue_kib = 1024\n");
    Daemon d(dir.path(), DaemonArgs(dir / "d.sock", true,
                                    {"--config", conf, "--source.wait_clients=2", "--server.stats_interval_s=0.2"}));
    if (d.WaitLog("waiting for 2 client(s)").empty()) {
      ADD_FAILURE() << d.Log();
      return 0;
    }
    Client reader(ConnectUnix(dir / "d.sock"), true);
    EXPECT_TRUE(reader.WaitFor(HasHello));
    write_file(conf, "[server]\nclient_queue_kib = 16\n");
    kill(d.pid(), SIGHUP);
    EXPECT_FALSE(d.WaitLog("config reloaded").empty()) << d.Log();
    Client stalled(ConnectUnix(dir / "d.sock"), false);
    EXPECT_TRUE(stalled.ok());
    // At the end the daemon waits a while for queues to empty: the stalled client reads
    // then, and gets what its socket held (the stream's start), a gap, and its queue
    // (the newest messages).
    EXPECT_FALSE(d.WaitLog("the recording ended", kRunDeadlineMs).empty()) << d.Log();
    stalled.Drain(10000);
    EXPECT_TRUE(reader.WaitEof());
    const double fps = ExpectCleanEnd(d, "with a stalled client");

    ExpectWholeStream(reader.lines(), "the reading client");
    const Stream r = Summarize(reader.lines());
    EXPECT_GT(r.max_stats_dropped, 0) << "stats never counted the stalled client's drops";
    const Stream s = Summarize(stalled.lines());
    EXPECT_EQ(s.invalid, 0);
    EXPECT_LT(s.poses, kFrames);
    EXPECT_GT(s.gaps, 0) << "the stalled client lost nothing: the queue was not small";
    EXPECT_EQ(s.last_seq, kFrames - 1) << "the stalled client's queue lost the newest poses, not the oldest";
    const std::size_t at = d.Log().find("clients served, ");
    const long dropped_total = at == std::string::npos ? -1 : std::atol(d.Log().c_str() + at + 16);
    std::printf("stalled client: %ld poses of %d reached it, stats said %ld dropped, the log %ld\n", s.poses, kFrames,
                r.max_stats_dropped, dropped_total);
    EXPECT_GE(dropped_total, r.max_stats_dropped);
    return fps;
  };
  ExpectFpsWithin10Percent(dir, stalled_run);
}

// 64 clients at once (half Unix, half TCP) with max_clients = 64: every one gets hello,
// model and every pose; a 65th is told "too many clients" and closed; the frame rate
// holds.
TEST(DaemonFault, SixtyFourClientsAndTheSixtyFifthRefused) {
  TempDir dir("daemon_many");
  auto many_run = [&]() -> double {
    Daemon d(dir.path(), DaemonArgs(dir / "d.sock", true, {"--server.max_clients=64", "--source.wait_clients=64"}));
    const int port = d.TcpPort();
    if (port <= 0) {
      ADD_FAILURE() << d.Log();
      return 0;
    }
    std::vector<int> fds;
    for (int i = 0; i < 64; ++i) fds.push_back(i % 2 ? ConnectTcp(port) : ConnectUnix(dir / "d.sock"));
    ClientGroup clients(fds);
    EXPECT_TRUE(clients.all_connected());
    EXPECT_TRUE(clients.WaitForEach(HasHello)) << d.Log();

    Client extra(ConnectTcp(port), true);
    EXPECT_TRUE(extra.WaitEof(10000)) << "the 65th client was not closed";
    const Client::Lines refused = extra.lines();
    EXPECT_EQ(refused, Client::Lines{R"({"type":"error","error":"too many clients"})"});

    EXPECT_TRUE(clients.WaitForEach([](const Client::Lines&, bool eof) { return eof; }));
    const double fps = ExpectCleanEnd(d, "with 64 clients");
    const ClientGroup::All all = clients.lines();
    for (std::size_t i = 0; i < all.size(); ++i)
      ExpectWholeStream(all[i], "client " + std::to_string(i) + (i % 2 ? " (tcp)" : " (unix)"));
    EXPECT_NE(d.Log().find("64 clients served"), std::string::npos) << d.Log();
    return fps;
  };
  ExpectFpsWithin10Percent(dir, many_run);
}

// Garbage, binary bytes and over-long lines on the Unix socket, a command on TCP: one
// error line each (valid JSON whatever the bytes), no command taken, the connection kept,
// and the stream goes on for everyone.
TEST(DaemonFault, BadLinesEachGetAnErrorAndTheStreamGoesOn) {
  TempDir dir("daemon_garbage");
  Daemon d(dir.path(), DaemonArgs(dir / "d.sock", true, {"--source.wait_clients=3"}));
  const int port = d.TcpPort();
  ASSERT_GT(port, 0) << d.Log();
  Client reader(ConnectUnix(dir / "d.sock"), true);
  Client bad(ConnectUnix(dir / "d.sock"), true);
  Client tcp(ConnectTcp(port), true);
  ASSERT_TRUE(reader.ok() && bad.ok() && tcp.ok());
  ASSERT_TRUE(reader.WaitFor(HasPose)) << d.Log();

  std::string binary;
  for (int i = 0; i < 3000; ++i) binary += static_cast<char>(i * 7 % 256 == '\n' ? 0 : i * 7 % 256);
  struct Case {
    std::string bytes, error;
  };
  const std::vector<Case> cases = {
      {"hello daemon\n", "not valid JSON"},
      {std::string("\x00\x01\x02\xff\xfe\x80{\"cmd\":\x00\"recalibrate\"}\n", 29), "not valid JSON"},
      {"\xc3\x28\xa0\xa1 not utf-8\r\n", "not valid JSON"},
      {std::string(5000, 'A') + "\n", "line too long"},
      {binary + "\n", "line too long"},
      {"[\"cmd\",\"recalibrate\"]\n", "not an object"},
      {R"({"cmd":"recalibrate","cmd":"recalibrate"})"
       "\n",
       "given twice"},
      {R"({"cmd":"recalibrate","please":true})"
       "\n",
       "unexpected member 'please'"},
      {R"({"cmd":"dance"})"
       "\n",
       "unknown command 'dance'"},
  };
  std::size_t expected = 0;
  for (const Case& c : cases) {
    ASSERT_TRUE(bad.Send(c.bytes));
    ++expected;
    ASSERT_TRUE(bad.WaitFor([&](const Client::Lines& l, bool) { return Summarize(l).errors.size() >= expected; }))
        << "no error line for " << json(c.error).dump();
    EXPECT_NE(Summarize(bad.lines()).errors.back().find(c.error), std::string::npos)
        << Summarize(bad.lines()).errors.back() << " (expected: " << c.error << ")";
  }
  // A command in pieces, as TCP may deliver it, is put back together first.
  ASSERT_TRUE(bad.Send("{\"cmd\":"));
  ASSERT_TRUE(reader.WaitFor(
      [n = CountType(reader.lines(), "pose")](const Client::Lines& l, bool) { return CountType(l, "pose") > n + 2; }));
  ASSERT_TRUE(bad.Send("\"dance\"}\n"));
  ASSERT_TRUE(bad.WaitFor([&](const Client::Lines& l, bool) { return Summarize(l).errors.size() > expected; }));
  EXPECT_NE(Summarize(bad.lines()).errors.back().find("unknown command 'dance'"), std::string::npos);

  ASSERT_TRUE(tcp.Send(R"({"cmd":"recalibrate"})"
                       "\n"));
  ASSERT_TRUE(tcp.WaitFor([](const Client::Lines& l, bool) { return !Summarize(l).errors.empty(); }));
  EXPECT_EQ(Summarize(tcp.lines()).errors[0], "commands are taken only on the Unix socket");

  // The bad clients were kept: poses still reach them after their errors.
  const long bad_poses = CountType(bad.lines(), "pose"), tcp_poses = CountType(tcp.lines(), "pose");
  EXPECT_TRUE(bad.WaitFor([&](const Client::Lines& l, bool) { return CountType(l, "pose") > bad_poses; }));
  EXPECT_TRUE(tcp.WaitFor([&](const Client::Lines& l, bool) { return CountType(l, "pose") > tcp_poses; }));
  EXPECT_TRUE(reader.WaitEof());
  ExpectCleanEnd(d, "after bad lines");
  ExpectWholeStream(reader.lines(), "the reading client");
  const Stream r = Summarize(reader.lines());
  EXPECT_EQ(r.states, std::vector<std::string>{"tracking"}) << "a refused command changed the state";
  EXPECT_TRUE(r.errors.empty()) << "another client's errors reached the reader";
  for (Client* c : {&bad, &tcp}) {
    const Stream s = Summarize(c->lines());
    EXPECT_EQ(s.invalid, 0) << "an error line is not valid JSON";
    EXPECT_EQ(s.gaps, 0);
    EXPECT_TRUE(s.acks.empty());
  }
  EXPECT_EQ(Summarize(bad.lines()).errors.size(), cases.size() + 1);
  EXPECT_EQ(Summarize(tcp.lines()).errors.size(), 1u);
}

// A client that sends garbage as fast as it can (on TCP: anyone can), and never reads
// its error lines: the server takes its input a bounded share at a time, so the other
// clients' poses keep coming (no pause of a second, none lost). Before that bound, the
// server thread read the flooder for as long as the flood lasted and sent nothing else.
TEST(DaemonFault, FloodingClientDoesNotHoldUpTheStream) {
  TempDir dir("daemon_flood");
  Daemon d(dir.path(), DaemonArgs(dir / "d.sock", true, {"--source.wait_clients=2"}));
  ASSERT_FALSE(d.WaitLog("waiting for 2 client(s)").empty()) << d.Log();
  Client reader(ConnectUnix(dir / "d.sock"), true);
  const int flooder = ConnectTcp(d.TcpPort());
  ASSERT_TRUE(reader.ok() && flooder >= 0);
  ASSERT_TRUE(reader.WaitFor([](const Client::Lines& l, bool) { return CountType(l, "pose") >= 10; })) << d.Log();

  std::string junk;
  while (junk.size() < 64 * 1024) junk += "this is not a command, just bytes that look like a line\n";
  const auto flood_start = Clock::now(), flood_end = flood_start + std::chrono::seconds(2);
  double megabytes = 0;
  while (Clock::now() < flood_end && SendAll(flooder, junk)) megabytes += static_cast<double>(junk.size()) / 1e6;
  close(flooder);
  ASSERT_TRUE(reader.WaitEof());
  ExpectCleanEnd(d, "after a flood");
  ExpectWholeStream(reader.lines(), "the reading client");

  double longest = 0;
  const std::vector<Clock::time_point> t = reader.pose_times();
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] > flood_start && t[i - 1] < flood_end)
      longest = std::max(longest, std::chrono::duration<double>(t[i] - t[i - 1]).count());
  std::printf("flooded %.0f MB in 2 s; the reader's longest wait for a pose meanwhile: %.3f s\n", megabytes, longest);
  EXPECT_LT(longest, 1.0) << "one client's flood held up everyone's poses";
}

// A command from a user who is neither the daemon's nor in its group (SO_PEERCRED): a
// forked child becomes `nobody` before it connects. Needs root to change user.
TEST(DaemonFault, CommandFromAnotherUserIsRefused) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root, to run a client as another user (setuid); CI runs as root";
  const passwd* pw = getpwnam("nobody");
  const uid_t uid = pw ? pw->pw_uid : 65534;
  const gid_t gid = pw ? pw->pw_gid : 65534;
  TempDir dir("daemon_user");
  chmod(dir.path().c_str(), 0711);  // nobody may reach the socket file inside
  Daemon d(dir.path(), DaemonArgs(dir / "d.sock", true, {"--source.wait_clients=1", "--server.socket_mode=0666"}));
  ASSERT_FALSE(d.WaitLog("waiting for 1 client(s)").empty()) << d.Log();
  Client reader(ConnectUnix(dir / "d.sock"), true);
  ASSERT_TRUE(reader.WaitFor(HasPose)) << d.Log();

  const std::string sock = dir / "d.sock";
  const pid_t child = fork();
  if (child == 0) {
    // Only system calls from here: the parent has threads.
    if (setgroups(0, nullptr) != 0 || setgid(gid) != 0 || setuid(uid) != 0) _exit(10);
    const int fd = ConnectUnix(sock);
    if (fd < 0) _exit(11);
    const char cmd[] = "{\"cmd\":\"recalibrate\"}\n";
    if (send(fd, cmd, sizeof cmd - 1, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof cmd - 1)) _exit(12);
    static char buf[1 << 16];
    std::size_t len = 0;
    for (;;) {
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, 10000) <= 0) _exit(13);
      const ssize_t n = recv(fd, buf + len, sizeof buf - len, 0);
      if (n <= 0) _exit(14);
      len += static_cast<std::size_t>(n);
      if (memmem(buf, len, "\"type\":\"error\",\"error\":\"not permitted", 37)) _exit(0);
      if (memmem(buf, len, "\"type\":\"ack\"", 12)) _exit(15);
      if (len > sizeof buf / 2) {  // keep the tail: a line may straddle reads
        std::memmove(buf, buf + len - 1024, 1024);
        len = 1024;
      }
    }
  }
  ASSERT_GT(child, 0);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10: setuid failed, 11: connect failed, 12: send, 13: no answer in 10 s, "
                                       "14: closed, 15: the command was taken";
  EXPECT_NE(d.Log().find("uid " + std::to_string(uid) + ")"), std::string::npos) << d.Log();
  EXPECT_TRUE(reader.WaitEof());
  ExpectCleanEnd(d, "after a command from another user");
  ExpectWholeStream(reader.lines(), "the reading client");
  EXPECT_EQ(Summarize(reader.lines()).states, std::vector<std::string>{"tracking"});
}

// Clients that vanish mid-message, 400 times during one run (connect, read a few bytes or
// send half a command, close; some with an RST, some after shutting their side): the
// daemon stays up, and once they are gone its fds are back to what they were early in
// the run and its RSS within 5 MiB of it. The recording is played 4 times (@fast, 1200
// frames) so that the run outlasts them: a paced one skips the frames the daemon is late
// for, and on a loaded machine it was so late that it delivered almost none.
TEST(DaemonFault, VanishingClientsLeakNeitherFdsNorMemory) {
  constexpr long kPlayed = 4 * kFrames;
  TempDir dir("daemon_vanish");
  Daemon d(dir.path(), DaemonArgs(dir / "d.sock", true, {"--source.wait_clients=1", "--source.loop=4"}));
  const int port = d.TcpPort();
  ASSERT_GT(port, 0) << d.Log();
  Client reader(ConnectUnix(dir / "d.sock"), true);
  ASSERT_TRUE(reader.WaitFor([](const Client::Lines& l, bool) { return CountType(l, "pose") >= 10; })) << d.Log();
  const int fds_early = FdCount(d.pid());
  const long rss_early = VmRssKib(d.pid());

  int connected = 0;
  const auto churn_start = Clock::now();
  for (int i = 0; i < 400; ++i) {
    const bool unix_socket = i % 2 == 0;
    const int fd = unix_socket ? ConnectUnix(dir / "d.sock") : ConnectTcp(port);
    if (fd < 0) continue;
    ++connected;
    char buf[64];
    pollfd p{fd, POLLIN, 0};
    switch (i % 6) {
      case 0:
      case 1:  // a few bytes of the greeting, then gone with the rest unread (TCP: an RST)
        if (poll(&p, 1, 2000) > 0) (void)recv(fd, buf, 1 + i % 40, 0);
        break;
      case 2:
      case 3:  // half a command, never finished
        (void)send(fd, "{\"cmd\":\"reca", 12, MSG_NOSIGNAL);
        break;
      case 4: {  // read a little, then an abortive close
        if (poll(&p, 1, 2000) > 0) (void)recv(fd, buf, sizeof buf, 0);
        const linger l{1, 0};
        setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
        break;
      }
      case 5:  // shuts its side first (the daemon keeps sending), then goes
        shutdown(fd, SHUT_WR);
        if (poll(&p, 1, 2000) > 0) (void)recv(fd, buf, sizeof buf, 0);
        break;
    }
    close(fd);
  }
  const double churn_s = std::chrono::duration<double>(Clock::now() - churn_start).count();
  EXPECT_EQ(connected, 400);

  // The daemon notices each one gone; wait for the fds to come back (bounded).
  int fds_late = FdCount(d.pid());
  for (const auto until = Clock::now() + std::chrono::seconds(5); fds_late != fds_early && Clock::now() < until;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    fds_late = FdCount(d.pid());
  }
  const long rss_late = VmRssKib(d.pid());
  const long poses_then = CountType(reader.lines(), "pose");
  ASSERT_TRUE(d.Running()) << "the daemon died\n" << d.Log();
  EXPECT_LT(poses_then, kPlayed) << "the run ended before the late sample: it says nothing";
  std::printf("400 vanishing clients in %.2f s: fds %d -> %d, VmRSS %ld -> %ld KiB (at pose %ld of %ld)\n", churn_s,
              fds_early, fds_late, rss_early, rss_late, poses_then, kPlayed);
  EXPECT_EQ(fds_late, fds_early);
  EXPECT_LE(rss_late, rss_early + 5 * 1024);

  EXPECT_TRUE(reader.WaitEof());
  EXPECT_EQ(d.Wait(kRunDeadlineMs), 0) << d.Log();
  long frames = 0;
  double fps = 0;
  EXPECT_TRUE(ParseStopped(d.Log(), &frames, &fps)) << d.Log();
  EXPECT_EQ(frames, kPlayed);
  ExpectWholeStream(reader.lines(), "the reading client", kPlayed);
  const std::size_t at = d.Log().find("clients served");
  const std::size_t num = d.Log().rfind(", ", at);
  EXPECT_EQ(std::atol(d.Log().c_str() + num + 2), 401) << "clients served: " << d.Log();
}

// {"cmd":"recalibrate"} on the Unix socket from the daemon's own user: an ack, and the
// stream goes back to calibrating (no pose from the old model after it), then collects
// a new window. SIGTERM then stops it cleanly.
TEST(DaemonFault, RecalibrateIsAcknowledgedAndCalibrates) {
  TempDir dir("daemon_recal");
  Daemon d(dir.path(), DaemonArgs(dir / "d.sock", true, {"--source.wait_clients=1"}));
  ASSERT_FALSE(d.WaitLog("waiting for 1 client(s)").empty()) << d.Log();
  Client c(ConnectUnix(dir / "d.sock"), true);
  ASSERT_TRUE(c.WaitFor([](const Client::Lines& l, bool) { return CountType(l, "pose") >= 20; })) << d.Log();
  ASSERT_TRUE(c.Send(R"({"cmd":"recalibrate"})"
                     "\n"));
  // The state changes inside the command, so `calibrating` comes just before the ack;
  // then progress as the new window fills.
  auto calibrating = [](const Client::Lines& l, bool) {
    const Stream s = Summarize(l);
    return !s.acks.empty() && std::count(s.states.begin(), s.states.end(), "calibrating") >= 2;
  };
  ASSERT_TRUE(c.WaitFor(calibrating)) << d.Log();
  kill(d.pid(), SIGTERM);
  EXPECT_TRUE(c.WaitEof());
  EXPECT_EQ(d.Wait(10000), 0) << d.Log();
  EXPECT_NE(d.Log().find("stopped: "), std::string::npos) << d.Log();

  const Client::Lines lines = c.lines();
  const Stream s = Summarize(lines);
  EXPECT_EQ(s.invalid, 0);
  EXPECT_EQ(s.acks, std::vector<std::string>{"recalibrate"});
  EXPECT_TRUE(s.errors.empty());
  EXPECT_EQ(s.gaps, 0);
  ASSERT_GE(s.states.size(), 3u);
  EXPECT_EQ(s.states[0], "tracking");
  EXPECT_EQ(s.states[1], "calibrating");
  const json first = json::parse(lines[s.state_at[1]]);
  EXPECT_EQ(first.value("reason", ""), "recalibration requested") << lines[s.state_at[1]];
  const json later = json::parse(lines[s.state_at[2]]);
  EXPECT_EQ(later.value("state", ""), "calibrating");
  EXPECT_GT(later.value("progress", 0.0), 0.0) << "the new window is not being collected";
  for (std::size_t i = s.state_at[1]; i < s.types.size(); ++i)
    EXPECT_NE(s.types[i], "pose") << "a pose from the dropped model after recalibrating";
  EXPECT_NE(d.Log().find("recalibrating, as a client asked"), std::string::npos) << d.Log();
}

}  // namespace
}  // namespace mn::testing
