// SPDX-License-Identifier: Apache-2.0
// marionetted's frame loop (see daemon.h). One thread reads the source and pushes each
// frame into the tracker (the C API); the tracker's messages go, inside that push, to
// the pose server's client queues; the server's own thread sends them. The same loop
// pings the systemd watchdog, so a capture that wedges stops the pings and systemd
// restarts the daemon, and it sends the periodic `stats` message.
#include "daemon.h"

#include <signal.h>
#include <systemd/sd-daemon.h>

#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "config.h"
#include "log.h"
#include "marionette/marionette.h"
#include "pose_server.h"
#include "source.h"

namespace mn::daemon {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<bool> g_reload{false};

extern "C" void on_signal(int sig) {
  if (sig == SIGHUP)
    g_reload = true;
  else
    g_stop = true;
}

void install_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGTERM, SIGINT, SIGHUP}) sigaction(s, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a client gone mid-send is an error code, not a death
}

constexpr std::size_t kLeastMessageQueueBytes = 4096;  // the smallest message queue the C API takes
constexpr long kRefusalsPerWarning = 100;              // a refused frame is logged once per this many
// At exit, how long queued poses may take to go out: after SIGTERM, and at the end of a recording.
constexpr int kDrainOnSignalMs = 200, kDrainAtEndMs = 2000;

// The C API's view of a captured frame (the pixels stay the source's).
mn_frame to_mn_frame(const CapturedFrame& cf) {
  mn_frame f{};
  f.struct_size = sizeof f;
  f.format = cf.format;
  f.data = cf.data;
  f.size_bytes = cf.size_bytes;
  f.width = cf.width;
  f.height = cf.height;
  f.stride_bytes = cf.stride_bytes;
  f.uv_data = cf.uv_data;
  f.uv_stride_bytes = cf.uv_stride_bytes;
  f.sequence = cf.sequence;
  f.timestamp_us = cf.timestamp_us;
  return f;
}

const char* kUsage =
    "usage: marionetted [--config FILE] [--source SRC] [--listen unix:PATH|tcp:HOST:PORT]...\n"
    "                   [--model FILE] [--SECTION.KEY=VALUE]... [--check-config]\n"
    "  SRC: replay:PATH[@fast] (a frames directory or a video), v4l2:/dev/videoN, libcamera:ID\n"
    "  every key of the config file can be set as --SECTION.KEY=VALUE (see marionetted.conf.example)\n";

struct CommandLine {
  std::string config_file;
  std::vector<std::string> overrides;  // "section.key=value", in order
  bool check_config = false;
};

// Returns 0 to go on, else the exit status (after printing why).
int parse_command_line(int argc, char** argv, CommandLine* cl) {
  bool listen_given = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      const std::string prefix = std::string(name) + "=";
      if (a.rfind(prefix, 0) == 0) return a.substr(prefix.size());
      if (i + 1 >= argc) throw std::string(std::string(name) + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--help" || a == "-h") {
        std::fputs(kUsage, stdout);
        return -1;
      } else if (a == "--version") {
        std::printf("marionetted %s\n", mn_version(nullptr));
        return -1;
      } else if (a == "--check-config") {
        cl->check_config = true;
      } else if (a == "--config" || a.rfind("--config=", 0) == 0) {
        cl->config_file = value("--config");
      } else if (a == "--source" || a.rfind("--source=", 0) == 0) {
        cl->overrides.push_back("source.uri=" + value("--source"));
      } else if (a == "--model" || a.rfind("--model=", 0) == 0) {
        cl->overrides.push_back("model.load=" + value("--model"));
      } else if (a == "--listen" || a.rfind("--listen=", 0) == 0) {
        // The first --listen replaces the file's list; the others add to it.
        const std::string v = value("--listen");
        cl->overrides.push_back(std::string("server.listen=") + (listen_given ? "+" : "") + v);
        listen_given = true;
      } else if (a.rfind("--", 0) == 0 && a.find('.') != std::string::npos) {
        const std::size_t eq = a.find('=');
        if (eq != std::string::npos)
          cl->overrides.push_back(a.substr(2));
        else if (i + 1 < argc)
          cl->overrides.push_back(a.substr(2) + "=" + argv[++i]);
        else
          throw std::string(a + " needs a value");
      } else {
        throw std::string("unknown argument '" + a + "'");
      }
    } catch (const std::string& e) {
      std::fprintf(stderr, "marionetted: %s\n%s", e.c_str(), kUsage);
      return 2;
    }
  }
  return 0;
}

// The file, then the command line over it, then the checks across keys.
bool build_config(const CommandLine& cl, DaemonOptions* out, std::string* why) {
  DaemonOptions c;
  if (!cl.config_file.empty() && !load_config_file(cl.config_file, &c, why)) return false;
  for (const std::string& o : cl.overrides) {
    // "+ADDR" adds a listen address to the ones the command line already gave.
    if (o.rfind("server.listen=+", 0) == 0) {
      ListenAddress a;
      if (!parse_listen(o.substr(15), &a, why)) {
        *why = "--listen: " + *why;
        return false;
      }
      c.listen.push_back(a);
      continue;
    }
    if (!apply_override(o, &c, why)) return false;
  }
  if (std::string e = validate_config(c); !e.empty()) {
    *why = e;
    return false;
  }
  *out = c;
  return true;
}

// The watchdog's period from systemd ($WATCHDOG_USEC), pinged at half of it.
struct Watchdog {
  std::uint64_t interval_us = 0;
  std::int64_t last_us = 0;
  Watchdog() {
    std::uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) > 0) interval_us = usec / 2;
  }
  void ping(std::int64_t now_us) {
    if (interval_us == 0 || now_us - last_us < static_cast<std::int64_t>(interval_us)) return;
    sd_notify(0, "WATCHDOG=1");
    last_us = now_us;
  }
};

// Frames, latency and the server's counters over one stats interval.
struct StatsWindow {
  std::int64_t start_us = 0;
  long frames = 0;
  double latency_sum_ms = 0, latency_max_ms = 0;
  void add(double latency_ms) {
    ++frames;
    latency_sum_ms += latency_ms;
    latency_max_ms = std::max(latency_max_ms, latency_ms);
  }
};

struct Daemon {
  DaemonOptions cfg;
  CommandLine cl;
  std::unique_ptr<Source> source;
  mn_tracker* tracker = nullptr;
  PoseServer server;
  int saved_model_id = 0;  // the newest model autosave has seen (a loaded one counts as seen)
  char stats_line[1536], capture_json[1024];

  ~Daemon() { mn_tracker_destroy(tracker); }

  std::string save_model(const char* why_saving) {
    if (cfg.model_save.empty())
      return error_message("no [model] save path is configured, so the model cannot be saved");
    char why[512] = "";
    const mn_status s = mn_tracker_save_model(tracker, cfg.model_save.c_str(), why, sizeof why);
    if (s != MN_OK) {
      log(LogLevel::kWarning, "model not saved (%s): %s: %s", why_saving, mn_status_str(s), why);
      return error_message(std::string("model not saved: ") + why);
    }
    log(LogLevel::kNotice, "model saved to %s (%s)", cfg.model_save.c_str(), why_saving);
    return "{\"type\":\"ack\",\"cmd\":\"save_model\"}\n";
  }

  std::string on_command(ClientCommand c) {
    if (c == ClientCommand::kRecalibrate) {
      const mn_status s = mn_tracker_recalibrate(tracker);
      if (s != MN_OK) return error_message(std::string("recalibrate: ") + mn_status_str(s));
      log(LogLevel::kNotice, "recalibrating, as a client asked");
      return "{\"type\":\"ack\",\"cmd\":\"recalibrate\"}\n";
    }
    return save_model("a client asked");
  }

  void reload() {
    DaemonOptions next;
    std::string why;
    if (!build_config(cl, &next, &why)) {
      log(LogLevel::kErr, "SIGHUP: config not reloaded, keeping the running one: %s", why.c_str());
      return;
    }
    for (const std::string& k : keys_needing_restart(cfg, next))
      log(LogLevel::kWarning, "SIGHUP: %s changed; it takes effect at the next restart", k.c_str());
    cfg.log_level = next.log_level;
    cfg.stats_interval_s = next.stats_interval_s;
    cfg.max_clients = next.max_clients;
    cfg.client_queue_kib = next.client_queue_kib;
    cfg.smooth = next.smooth;
    mn_tracker_set_smoothing(tracker, cfg.smooth ? 1 : 0);
    cfg.model_save = next.model_save;
    cfg.model_autosave = next.model_autosave;
    set_log_level(cfg.log_level);
    server.set_limits(cfg.max_clients, static_cast<std::size_t>(cfg.client_queue_kib) * 1024);
    log(LogLevel::kNotice, "config reloaded");
  }

  void send_stats(const StatsWindow& w, std::int64_t now_us) {
    mn_status_info st{};
    st.struct_size = sizeof st;
    if (mn_tracker_status(tracker, &st) != MN_OK) return;
    const ServerStats ss = server.stats();
    const double seconds = std::max(1e-6, static_cast<double>(now_us - w.start_us) / 1e6);
    source->stats_json(capture_json, sizeof capture_json);  // "" for a recording
    const int n = std::snprintf(
        stats_line, sizeof stats_line,
        "{\"type\":\"stats\",\"t_us\":%" PRId64 ",\"state\":\"%s\",\"fps\":%.2f,\"frames\":%" PRId64
        ",\"dropped_frames\":%" PRId64 ",\"rejected_frames\":%" PRId64
        ",\"latency_ms\":{\"mean\":%.3f,\"max\":%.3f},\"clients\":%d,\"dropped_messages\":%ld%s%s}\n",
        now_us, mn_state_str(st.state), static_cast<double>(w.frames) / seconds, st.frames_pushed, st.frames_dropped,
        st.frames_rejected, w.frames ? w.latency_sum_ms / static_cast<double>(w.frames) : 0.0, w.latency_max_ms,
        ss.clients, ss.dropped_messages, capture_json[0] ? "," : "", capture_json);
    if (n > 0 && static_cast<std::size_t>(n) < sizeof stats_line)
      server.broadcast(stats_line, static_cast<std::size_t>(n));
  }

  Watchdog watchdog;

  mn_status_info status() {
    mn_status_info st{};
    st.struct_size = sizeof st;
    mn_tracker_status(tracker, &st);  // (on failure: zeros, i.e. not learning, so no wait)
    return st;
  }

  // What the frame loop does between frames, and while it waits: SIGHUP, the watchdog,
  // the clients' commands (run here, on this one thread, so that a save never races a
  // reload or another save, and the pose server's thread never waits for the tracker),
  // and the autosave of a model that just arrived.
  void service() {
    if (g_reload.exchange(false)) reload();
    watchdog.ping(monotonic_us());
    PendingCommand pc;
    while (server.next_command(&pc)) server.reply(pc.client, on_command(pc.command));
    if (cfg.model_autosave) {
      const int id = status().model_id;
      if (id != saved_model_id) {
        saved_model_id = id;
        save_model("autosave of a new model");
      }
    }
  }

  template <typename Condition>
  void wait_while(Condition busy) {
    while (!g_stop && busy()) {
      service();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  int run() {
    if (!open_the_source() || !create_tracker() || !start_server()) return 1;
    if (!cfg.model_load.empty()) load_model();
    sd_notify(0, "READY=1");
    // A recording can wait for its audience, so that a client sees every frame's pose.
    if (cfg.source_wait_clients > 0) {
      log(LogLevel::kInfo, "waiting for %d client(s) before the first frame", cfg.source_wait_clients);
      wait_while([&] { return server.stats().clients < cfg.source_wait_clients; });
    }
    const std::int64_t loop_start_us = monotonic_us();
    const long frames_taken = frame_loop(loop_start_us);
    shut_down(frames_taken, static_cast<double>(monotonic_us() - loop_start_us) / 1e6);
    return 0;
  }

  bool open_the_source() {
    SourceOptions so;
    so.uri = cfg.source_uri;
    so.loop = cfg.source_loop;
    so.fps = cfg.source_fps;
    so.format = cfg.source_format;
    so.width = cfg.source_width;
    so.height = cfg.source_height;
    so.buffers = cfg.source_buffers;
    std::string why;
    source = open_source(so, &why);
    if (!source) {
      log(LogLevel::kErr, "cannot open the source: %s", why.c_str());
      return false;
    }
    log(LogLevel::kInfo, "source %s", source->describe().c_str());
    return true;
  }

  bool create_tracker() {
    mn_config mc;
    mn_config_init(&mc);
    mc.width = source->width();
    mc.height = source->height();
    mc.window_frames = cfg.window_frames;
    mc.ring_frames = cfg.ring_frames;
    mc.particles = cfg.particles;
    mc.smooth = cfg.smooth ? 1 : 0;
    mc.recalibrate_after_lost = cfg.recalibrate_after_lost;
    // Every message goes to the callback below, never to the polling queue: the least
    // the API takes instead of its 1 MiB default, out of a kiosk's arena.
    mc.message_queue_bytes = kLeastMessageQueueBytes;
    std::size_t arena = 0;
    mn_status s = mn_memory_required(&mc, &arena);
    if (s == MN_OK) s = mn_tracker_create(&mc, nullptr, 0, &tracker);
    if (s != MN_OK) {
      log(LogLevel::kErr, "cannot create the tracker for %dx%d frames: %s", mc.width, mc.height, mn_status_str(s));
      return false;
    }
    log(LogLevel::kInfo, "tracker: %dx%d, arena %.1f MiB", mc.width, mc.height, static_cast<double>(arena) / 1048576);
    mn_tracker_set_message_callback(
        tracker,
        [](void* user, const char* line, std::size_t n) { static_cast<Daemon*>(user)->server.broadcast(line, n); },
        this);
    return true;
  }

  bool start_server() {
    ServerOptions opt;
    opt.listen = cfg.listen;
    opt.max_clients = cfg.max_clients;
    opt.queue_bytes = static_cast<std::size_t>(cfg.client_queue_kib) * 1024;
    opt.socket_mode = cfg.socket_mode;
    std::string why;
    if (!server.start(opt, &why)) {
      log(LogLevel::kErr, "cannot listen: %s", why.c_str());
      return false;
    }
    for (const std::string& e : server.endpoints()) log(LogLevel::kInfo, "listening on %s", e.c_str());
    return true;
  }

  void load_model() {
    char reason[512] = "";
    const mn_status s = mn_tracker_load_model(tracker, cfg.model_load.c_str(), reason, sizeof reason);
    if (s == MN_OK) {
      saved_model_id = status().model_id;  // loaded, not learnt: nothing new to autosave
      log(LogLevel::kInfo, "model %s loaded: tracking without calibration", cfg.model_load.c_str());
    } else {
      log(LogLevel::kWarning, "model %s refused (%s): %s; calibrating instead", cfg.model_load.c_str(),
          mn_status_str(s), reason);
    }
  }

  // Frames from the source into the tracker until SIGTERM or the end of a recording;
  // returns how many the tracker took.
  long frame_loop(std::int64_t start_us) {
    StatsWindow window;
    window.start_us = start_us;
    long frames_taken = 0;
    long bad_frames = 0;
    CapturedFrame cf;
    std::string why;
    while (!g_stop) {
      service();
      const std::int64_t now = monotonic_us();
      if (cfg.stats_interval_s > 0 && now - window.start_us >= static_cast<std::int64_t>(cfg.stats_interval_s * 1e6)) {
        send_stats(window, now);
        window = StatsWindow{};
        window.start_us = now;
      }
      const Source::Next next = source->next(&cf, &why);
      if (next == Source::Next::kEnd) {
        end_of_recording(why);
        break;
      }
      if (next == Source::Next::kRetry) continue;
      if (source->lossless()) {
        // A recording @fast waits for the tracker instead of letting its ring drop frames;
        // waiting here, not inside the push, keeps SIGTERM and the watchdog answered.
        wait_while([&] {
          const mn_status_info st = status();
          return st.learning && st.ring_free == 0;
        });
        if (g_stop) break;
      }
      if (!push(cf, &bad_frames)) continue;
      window.add(static_cast<double>(monotonic_us() - cf.timestamp_us) / 1000.0);
      ++frames_taken;
    }
    return frames_taken;
  }

  void end_of_recording(const std::string& why) {
    if (!why.empty()) log(LogLevel::kWarning, "the recording stopped early: %s", why.c_str());
    log(LogLevel::kNotice, "the recording ended");
    // Every frame read gets its pose before the stream closes: wait for a model being
    // learnt here (answering signals, commands and the watchdog), then catch up.
    wait_while([&] { return status().learning != 0; });
    if (!g_stop) mn_tracker_finish(tracker);
    service();  // (autosaves a model learnt at the very end)
  }

  // One frame into the tracker; false when it refused the frame.
  bool push(const CapturedFrame& cf, long* bad_frames) {
    const mn_frame f = to_mn_frame(cf);
    const mn_status s = mn_tracker_push_frame(tracker, &f);
    if (s == MN_OK) return true;
    // A bad frame is skipped; the stream goes on. Said once in a while, not per frame.
    if ((*bad_frames)++ % kRefusalsPerWarning == 0)
      log(LogLevel::kWarning, "frame %" PRId64 " refused: %s (%ld so far)", cf.sequence, mn_status_str(s), *bad_frames);
    return false;
  }

  void shut_down(long frames_taken, double loop_s) {
    sd_notify(0, "STOPPING=1");
    // Poses already queued still go out; a stalled client does not hold the exit up.
    server.drain(g_stop ? kDrainOnSignalMs : kDrainAtEndMs);
    const ServerStats ss = server.stats();
    server.stop();
    const bool learning = status().learning != 0;
    log(LogLevel::kInfo,
        "stopped: %ld frames in %.2f s (%.1f fps), %ld clients served, %ld messages dropped for slow clients",
        frames_taken, loop_s, static_cast<double>(frames_taken) / std::max(loop_s, 1e-6), ss.accepted,
        ss.dropped_messages);
    if (g_stop && learning) exit_while_learning();
    mn_tracker_destroy(tracker);  // cancels a model being learnt
    tracker = nullptr;
  }

  // A model half learnt is only lost work, and nothing is being written (saves run on
  // this thread): on a signal the process ends now rather than after the worker's
  // current stage, which can take seconds on a loaded core. _Exit, because the worker
  // thread would otherwise run on into the static destructors that exit() calls.
  [[noreturn]] static void exit_while_learning() {
    log(LogLevel::kInfo, "a model was being learnt: exiting without waiting for it");
    std::fflush(nullptr);
    std::_Exit(0);
  }
};

}  // namespace

int run_daemon(int argc, char** argv) {
  auto d = std::make_unique<Daemon>();
  if (const int rc = parse_command_line(argc, argv, &d->cl); rc != 0) return rc < 0 ? 0 : rc;
  std::string why;
  if (!build_config(d->cl, &d->cfg, &why)) {
    std::fprintf(stderr, "marionetted: %s\n", why.c_str());
    return 2;
  }
  if (d->cl.check_config) {
    std::printf("%s", format_config(d->cfg).c_str());
    std::printf("marionetted: config ok\n");
    return 0;
  }
  set_log_level(d->cfg.log_level);
  install_signals();
  return d->run();
}

}  // namespace mn::daemon
