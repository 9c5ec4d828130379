// SPDX-License-Identifier: Apache-2.0
// marionetted as a kiosk integrator meets it: a real process on a recorded sequence,
// real clients (marionette-client) on its Unix and TCP sockets, real signals.
//  - @fast drops no frame, so each client's stream equals `marionette replay` on the
//    same frames message for message (only the capture timestamps differ), from the
//    daemon and from the lean daemon (no OpenCV I/O) alike;
//  - SIGTERM stops it within a second, even while a model is being learnt;
//  - SIGHUP reloads the config, and a bad one is refused with the running one kept;
//  - bad config, bad source and a corrupt model file each get a clear reason;
//  - systemd hears READY, the watchdog pings from the frame loop, and STOPPING;
//  - a capture that wedges (a read that never returns: here a frame file swapped for a
//    FIFO nobody writes) stops the pings, so systemd's watchdog would restart it. (The
//    V4L2 source itself never blocks longer than its poll timeout: its unit tests.)
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.h"
#include "daemon_runner.h"

namespace mn::testing {
namespace {

using json = nlohmann::json;

class Daemon : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("daemon");
    const RunResult r = run_marionette({"synth", "upper-body", "--out", *dir_ / "rec", "--frames", "150"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string rec() { return *dir_ / "rec"; }
  static TempDir* dir_;
};
TempDir* Daemon::dir_ = nullptr;

// The stream's messages without what may rightly differ between runs: stats lines
// (timing) and capture timestamps.
std::vector<json> comparable(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    json j = json::parse(line);
    if (j["type"] == "stats") continue;
    j.erase("t_us");
    out.push_back(j);
  }
  return out;
}

TEST_F(Daemon, AFastReplayStreamsTheSameMessagesAsMarionetteReplayOnBothSockets) {
  TempDir t("daemon_e2e");
  const RunResult r = run_marionette({"replay", rec(), "--out", t / "replay.jsonl", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<json> want = comparable(read_file(t / "replay.jsonl"));
  long poses = 0;
  for (const json& j : want) poses += j["type"] == "pose";
  ASSERT_EQ(poses, 150) << "replay gives every frame a pose";

  // Two ring sizes, two paths: with 90 frames the recording ends while the model is still
  // being learnt (the end waits for it, then catches up); with 20 the ring fills during
  // acquisition and @fast waits for room (then catches up a few frames a push). And the
  // lean daemon (frames read by libpng, no OpenCV I/O: firmware_app/replay_reader.h),
  // which must stream the same and map none of OpenCV's imgcodecs or videoio.
  struct Run {
    const char* program;
    const char* ring;
  };
  for (const Run& run_of : {Run{"marionetted", "90"}, Run{"marionetted", "20"}, Run{"marionetted-lean", "90"}}) {
    const std::string program = run_of.program, ring = run_of.ring;
    SCOPED_TRACE(program + ", ring of " + ring + " frames");
    const std::string run = program + "_ring" + ring + "_";  // every file its own: no stale log or port
    ChildProcess d(program,
                   {"--source", "replay:" + rec() + "@fast", "--listen", "unix:" + t / (run + "p.sock"), "--listen",
                    "tcp:127.0.0.1:0", "--source.wait_clients=2", "--pipeline.smooth=false",
                    "--pipeline.ring_frames=" + ring, "--server.stats_interval_s=0.5"},
                   t / (run + "daemon.log"));
    ASSERT_TRUE(d.wait_for_log("waiting for 2 client", 10)) << d.log();
    const std::string maps = read_file("/proc/" + std::to_string(d.pid()) + "/maps");
    const bool opencv_io =
        maps.find("libopencv_imgcodecs") != std::string::npos || maps.find("libopencv_videoio") != std::string::npos;
    EXPECT_EQ(opencv_io, program == "marionetted") << "OpenCV's I/O libraries mapped or not, as built";
    const std::string tcp = d.tcp_address();
    ASSERT_FALSE(tcp.empty()) << d.log();
    ChildProcess unix_client("marionette-client", {"unix:" + t / (run + "p.sock"), "--out", t / (run + "unix.jsonl")},
                             t / (run + "u.log"));
    ChildProcess tcp_client("marionette-client", {tcp, "--out", t / (run + "tcp.jsonl")}, t / (run + "t.log"));
    ASSERT_EQ(d.wait(120), 0) << d.log();
    EXPECT_EQ(unix_client.wait(10), 0) << unix_client.log();
    EXPECT_EQ(tcp_client.wait(10), 0) << tcp_client.log();
    for (const char* name : {"unix.jsonl", "tcp.jsonl"}) {
      const std::string text = read_file(t / (run + name));
      EXPECT_NE(text.find("\"type\":\"stats\""), std::string::npos) << name << ": no stats message";
      const std::vector<json> got = comparable(text);
      ASSERT_EQ(got.size(), want.size()) << name;
      for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], want[i]) << name << ", message " << i;
    }
    EXPECT_NE(d.log().find("stopped: 150 frames"), std::string::npos) << d.log();
  }
}

TEST_F(Daemon, SigtermStopsItWithinASecondEvenWhileAModelIsBeingLearnt) {
  TempDir t("daemon_term");
  // @fast: the 60-frame window fills however loaded the machine is (a paced replay drops
  // frames when it is, and every drop starts the window again); acquisition then takes seconds.
  ChildProcess d(
      "marionetted",
      {"--source", "replay:" + rec() + "@fast", "--listen", "unix:" + t / "p.sock", "--source.wait_clients=1"},
      t / "daemon.log");
  ASSERT_TRUE(d.wait_for_log("waiting for 1 client", 10)) << d.log();
  ChildProcess client("marionette-client", {"unix:" + t / "p.sock", "--out", t / "c.jsonl"}, t / "c.log");
  const auto t0 = std::chrono::steady_clock::now();
  bool acquiring = false;
  while (!acquiring && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    acquiring = read_file(t / "c.jsonl").find("\"state\":\"acquiring\"") != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(acquiring) << d.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // well inside acquisition
  const auto sent = std::chrono::steady_clock::now();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(5), 0) << d.log();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  std::printf("SIGTERM during acquisition: exited in %.3f s\n", took);
  EXPECT_LT(took, 1.0) << "SIGTERM took " << took << " s\n" << d.log();
  EXPECT_EQ(client.wait(5), 0) << "the client sees the stream end";
  EXPECT_FALSE(std::filesystem::exists(t / "p.sock")) << "the socket file is removed";
}

TEST_F(Daemon, SighupReloadsTheConfigAndKeepsTheRunningOneWhenTheNewOneIsBad) {
  TempDir t("daemon_hup");
  const std::string conf = t / "m.conf";
  const std::string base = "[source]\nuri = replay:" + rec() + "\nloop = 0\n[server]\nlisten = unix:" + t / "p.sock" +
                           "\nstats_interval_s = 0.2\n";
  write_file(conf, base + "[log]\nlevel = info\n");
  ChildProcess d("marionetted", {"--config", conf}, t / "daemon.log");
  ASSERT_TRUE(d.wait_for_log("listening on unix:", 10)) << d.log();
  write_file(conf, base + "[log]\nlevel = debug\n[server]\nmax_clients = 3\n");
  d.signal(SIGHUP);
  ASSERT_TRUE(d.wait_for_log("config reloaded", 5)) << d.log();
  write_file(conf, base + "[server]\nmax_clients = zero\n");
  d.signal(SIGHUP);
  ASSERT_TRUE(d.wait_for_log("config not reloaded", 5)) << d.log();
  EXPECT_NE(d.log().find("m.conf:8"), std::string::npos) << "the reason names file and line:\n" << d.log();
  // Still serving: a client gets the stream.
  ChildProcess client("marionette-client", {"unix:" + t / "p.sock", "--out", t / "c.jsonl", "--seconds", "0.5"},
                      t / "c.log");
  EXPECT_EQ(client.wait(10), 0);
  EXPECT_NE(read_file(t / "c.jsonl").find("\"type\":\"hello\""), std::string::npos);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(5), 0) << d.log();
}

TEST_F(Daemon, CheckConfigNamesTheFileLineAndKey) {
  TempDir t("daemon_check");
  write_file(t / "bad.conf", "[source]\nuri = replay:/x\n[server]\nmax_clients = 0\n");
  ChildProcess bad("marionetted", {"--config", t / "bad.conf", "--check-config"}, t / "bad.log");
  EXPECT_EQ(bad.wait(10), 2);
  EXPECT_NE(bad.log().find("bad.conf:4"), std::string::npos) << bad.log();
  EXPECT_NE(bad.log().find("max_clients"), std::string::npos) << bad.log();
  write_file(t / "good.conf", "[source]\nuri = replay:/x\n");
  ChildProcess good("marionetted", {"--config", t / "good.conf", "--check-config", "--pipeline.particles=200"},
                    t / "good.log", t / "good.out");
  EXPECT_EQ(good.wait(10), 0) << good.log();
  EXPECT_NE(read_file(t / "good.out").find("config ok"), std::string::npos);
  ChildProcess typo("marionetted", {"--config", t / "good.conf", "--check-config", "--pipeline.particle=200"},
                    t / "typo.log");
  EXPECT_EQ(typo.wait(10), 2);
  EXPECT_NE(typo.log().find("particle"), std::string::npos) << typo.log();
}

TEST_F(Daemon, ABadSourceOrACorruptModelFileGetsAReason) {
  TempDir t("daemon_bad");
  ChildProcess nosrc("marionetted", {"--source", "replay:" + t / "missing", "--listen", "unix:" + t / "p.sock"},
                     t / "nosrc.log");
  EXPECT_EQ(nosrc.wait(10), 1);
  EXPECT_NE(nosrc.log().find("missing"), std::string::npos) << nosrc.log();

  write_file(t / "model.json", "{\"format\":\"marionette-model\",\"version\":1,\"links\":[{");
  ChildProcess d("marionetted",
                 {"--source", "replay:" + rec() + "@fast", "--listen", "unix:" + t / "p.sock", "--model",
                  t / "model.json", "--source.wait_clients=1"},
                 t / "daemon.log");
  ASSERT_TRUE(d.wait_for_log("waiting for 1 client", 10)) << d.log();
  EXPECT_NE(d.log().find("refused"), std::string::npos) << d.log();
  ChildProcess client("marionette-client", {"unix:" + t / "p.sock", "--out", t / "c.jsonl"}, t / "c.log");
  EXPECT_EQ(d.wait(120), 0) << d.log();
  EXPECT_EQ(client.wait(10), 0);
  EXPECT_NE(read_file(t / "c.jsonl").find("\"state\":\"calibrating\""), std::string::npos) << "it calibrates instead";
}

TEST_F(Daemon, SavesTheModelItLearntWhenAClientAsks) {
  TempDir t("daemon_save");
  ChildProcess d("marionetted",
                 {"--source", "replay:" + rec() + "@fast", "--source.loop=0", "--listen", "unix:" + t / "p.sock",
                  "--model.save=" + t / "saved.json"},
                 t / "daemon.log");
  ASSERT_TRUE(d.wait_for_log("listening on unix:", 10)) << d.log();
  // Wait for the model: a client that reads until the first pose.
  ChildProcess first("marionette-client", {"unix:" + t / "p.sock", "--poses", "1", "--quiet"}, t / "f.log");
  ASSERT_EQ(first.wait(60), 0) << d.log();
  ChildProcess asker(
      "marionette-client",
      {"unix:" + t / "p.sock", "--send", "{\"cmd\":\"save_model\"}", "--out", t / "a.jsonl", "--seconds", "3"},
      t / "a.log");
  ASSERT_EQ(asker.wait(10), 0);
  EXPECT_NE(read_file(t / "a.jsonl").find("{\"type\":\"ack\",\"cmd\":\"save_model\"}"), std::string::npos)
      << read_file(t / "a.jsonl").substr(0, 2000) << d.log();
  const RunResult check = run_marionette({"eval", "--gt", rec() + "/gt.json", "--model", t / "saved.json", "--json"});
  EXPECT_EQ(check.exit_code, 0) << check.err;
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(5), 0) << d.log();
}

// systemd's side of Type=notify: a datagram socket the daemon's sd_notify writes to.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    bound_ = bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~NotifySocket() {
    close(fd_);
    unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  /// The next notification, or "" after `timeout_ms`.
  std::string next(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return "";
    char buf[512];
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

TEST_F(Daemon, TellsSystemdItIsReadyPingsTheWatchdogFromTheFrameLoopAndSaysItIsStopping) {
  TempDir t("daemon_notify");
  NotifySocket notify(t / "notify.sock");
  ASSERT_TRUE(notify.bound());
  // A 2 s watchdog: the daemon pings every second while frames flow (30 fps, 150 frames: 5 s),
  // through the calibration window and the acquisition that follows it. (A shorter one
  // tests the machine: on two loaded cores the frame loop's own frames can take 0.6 s.)
  ChildProcess d("marionetted", {"--source", "replay:" + rec(), "--listen", "unix:" + t / "p.sock"}, t / "daemon.log",
                 "", {"NOTIFY_SOCKET=" + t / "notify.sock", "WATCHDOG_USEC=2000000"});
  std::string first = notify.next(10000);
  EXPECT_NE(first.find("READY=1"), std::string::npos) << first << d.log();
  int pings = 0;
  auto last = std::chrono::steady_clock::now();
  double longest_gap = 0;
  const auto until = last + std::chrono::seconds(4);
  while (std::chrono::steady_clock::now() < until) {
    const std::string m = notify.next(1000);
    if (m.find("WATCHDOG=1") == std::string::npos) continue;
    const auto now = std::chrono::steady_clock::now();
    if (pings++ > 0) longest_gap = std::max(longest_gap, std::chrono::duration<double>(now - last).count());
    last = now;
  }
  std::printf("watchdog: %d pings in 4 s, longest gap %.3f s (WatchdogSec 2 s)\n", pings, longest_gap);
  EXPECT_GE(pings, 3) << "about one a second";
  EXPECT_LT(longest_gap, 2.0) << "a gap longer than WatchdogSec would have restarted it";
  d.signal(SIGTERM);
  bool stopping = false;
  for (std::string m = notify.next(2000); !m.empty() && !stopping; m = notify.next(2000))
    stopping = m.find("STOPPING=1") != std::string::npos;
  EXPECT_TRUE(stopping);
  EXPECT_EQ(d.wait(5), 0) << d.log();
}

TEST_F(Daemon, AWedgedCaptureStopsTheWatchdogPings) {
  TempDir t("daemon_wedge");
  NotifySocket notify(t / "notify.sock");
  ASSERT_TRUE(notify.bound());
  // The first 60 frames of the recording, paced at 30 fps: frame 45 is due after 1.5 s.
  std::vector<std::filesystem::path> frames;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(rec()) / "frames"))
    if (e.is_regular_file() && e.path().extension() == ".png") frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  ASSERT_GE(frames.size(), 60u);
  std::filesystem::create_directories(t / "frames");
  for (std::size_t i = 0; i < 60; ++i) std::filesystem::copy_file(frames[i], t / "frames" / frames[i].filename());
  ChildProcess d("marionetted", {"--source", "replay:" + t / "frames", "--listen", "unix:" + t / "p.sock"},
                 t / "daemon.log", "", {"NOTIFY_SOCKET=" + t / "notify.sock", "WATCHDOG_USEC=600000"});
  ASSERT_NE(notify.next(10000).find("READY=1"), std::string::npos) << d.log();
  // The frame list is taken: now frame 45 becomes a FIFO, whose open() blocks for ever.
  const std::string wedge = t / "frames" / frames[45].filename();
  ASSERT_EQ(unlink(wedge.c_str()), 0);
  ASSERT_EQ(mkfifo(wedge.c_str(), 0600), 0);
  int pings = 0;
  auto last_ping = std::chrono::steady_clock::now();
  const auto until = last_ping + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < until) {
    if (notify.next(200).find("WATCHDOG=1") == std::string::npos) continue;
    ++pings;
    last_ping = std::chrono::steady_clock::now();
  }
  const double silent_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_ping).count();
  std::printf("wedged capture: %d pings, then silent for %.2f s (WatchdogSec 0.6 s)\n", pings, silent_s);
  EXPECT_GE(pings, 3) << "pings while frames flowed";
  EXPECT_GT(silent_s, 2.0) << "the pings must stop while the frame loop is stuck";
  EXPECT_TRUE(d.running()) << "wedged, not dead: restarting it is the watchdog's job";
  d.signal(SIGKILL);  // what systemd does once the watchdog fires
  d.wait(5);
}

// The daemon's resident memory on a 640x480 pipeline, sampled from /proc every 50 ms
// through calibration, acquisition and tracking. The lean daemon (the kiosk's build: no
// OpenCV I/O) is the one measured; its file-backed part (code and read-only data of every
// library) and its peak are held under bounds that fail on regression.
TEST_F(Daemon, TheLeanDaemonsResidentMemoryAt640x480) {
  TempDir t("daemon_rss");
  ChildProcess d(
      "marionetted-lean",
      {"--source", "replay:" + rec() + "@fast", "--listen", "unix:" + t / "p.sock", "--source.wait_clients=1"},
      t / "daemon.log");
  ASSERT_TRUE(d.wait_for_log("waiting for 1 client", 10)) << d.log();
  ChildProcess client("marionette-client", {"unix:" + t / "p.sock", "--out", t / "c.jsonl"}, t / "c.log");
  const std::string status_path = "/proc/" + std::to_string(d.pid()) + "/status";
  auto kib = [](const std::string& status, const std::string& key) {
    const std::size_t at = status.find(key + ":");
    return at == std::string::npos ? -1L : std::stol(status.substr(at + key.size() + 1));
  };
  long peak_rss = 0, peak_anon = 0, peak_file = 0, hwm = 0;
  while (d.running()) {
    const std::string st = read_file(status_path);
    if (st.empty()) break;
    peak_rss = std::max(peak_rss, kib(st, "VmRSS"));
    peak_anon = std::max(peak_anon, kib(st, "RssAnon"));
    peak_file = std::max(peak_file, kib(st, "RssFile"));
    hwm = std::max(hwm, kib(st, "VmHWM"));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(d.wait(60), 0) << d.log();
  EXPECT_EQ(client.wait(10), 0);
  std::printf("lean marionetted, 640x480: VmHWM %.1f MiB; sampled peaks VmRSS %.1f, RssAnon %.1f, RssFile %.1f MiB\n",
              hwm / 1024.0, peak_rss / 1024.0, peak_anon / 1024.0, peak_file / 1024.0);
  ASSERT_GT(hwm, 0) << "no /proc sample";
  EXPECT_LT(peak_file, 24 * 1024) << "libraries mapped: OpenCV's I/O would add about 50 MiB";
  EXPECT_LT(hwm, 160 * 1024) << "arena + acquisition's heap + code";
}

}  // namespace
}  // namespace mn::testing
