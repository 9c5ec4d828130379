// SPDX-License-Identifier: Apache-2.0
// marionetted's configuration: the INI file (firmware_app/marionetted.conf.example lists
// every key with its default and range), the "section.key=value" command-line overrides
// and the SIGHUP reload rules. One table of keys (config.cpp) serves the file, the
// overrides, validation and formatting, so each key has exactly one parser and one range.
//
// What a file may contain (the parser is Debian's libinih, with checks of our own so that
// nothing is silently ignored or half-read):
//   - "[section]" lines, "key = value" lines (":" also separates) and comment lines that
//     start with ';' or '#'; a UTF-8 BOM and CRLF line ends are accepted.
//   - An inline comment starts with ';' after a space ("fps = 30 ; pacing"); '#' after a
//     value is refused, since inih would keep it as part of the value.
//   - Lines of at most 199 bytes (inih's line buffer); no NUL bytes.
//   - No indented key or section lines: Debian builds inih with INI_ALLOW_MULTILINE, which
//     would read an indented line as the continuation of the previous value (and an
//     indented "[section]" as a value), so every value is one line and starts in column 1.
//   - Values are taken verbatim after trimming: no quotes (a quoted value is refused), no
//     escapes, and none starts with ';'. Every key at most once per file; unknown sections
//     and keys are errors.
#pragma once

#include <string>
#include <vector>

namespace mn::daemon {

/// One address the pose server listens on: "unix:PATH" or "tcp:HOST:PORT" (an IPv6 HOST
/// in brackets: "tcp:[::1]:7000"). `text` is the address as written (trimmed).
struct ListenAddress {
  enum class Kind { kUnix, kTcp };
  Kind kind = Kind::kUnix;
  std::string path;  // kUnix: the socket file, absolute or relative
  std::string host;  // kTcp: an IPv4/IPv6 literal (no brackets) or "localhost"
  int port = 0;      // kTcp: 0..65535, 0 = any free port
  std::string text;
};

/// The parsed form of [source] uri.
struct SourceUri {
  enum class Kind { kV4l2, kLibcamera, kReplay };
  Kind kind = Kind::kReplay;
  std::string target;  // the device path, the libcamera camera id, or the recording's path
  bool fast = false;   // replay only: "@fast", as fast as possible without dropping a frame
};

/// Severities as syslog(3) numbers them, so the daemon can hand them to the journal as is.
enum class LogLevel { kErr = 3, kWarning = 4, kNotice = 5, kInfo = 6, kDebug = 7 };
/// "err", "warning", "notice", "info" or "debug".
const char* log_level_name(LogLevel level);

struct DaemonOptions {
  // [source]
  std::string source_uri;                       // required: v4l2:/dev/videoN | libcamera:ID | replay:PATH[@fast]
  int source_loop = 1;                          // replay: times to play the recording, 0 = forever
  int source_wait_clients = 0;                  // replay: clients to wait for before the first frame
  double source_fps = 30.0;                     // replay pacing unless @fast; v4l2: the frame rate asked for
  std::string source_format = "auto";           // v4l2: YUYV | NV12 | GREY | MJPEG | auto
  int source_width = 640, source_height = 480;  // v4l2: asked for (the driver's answer is used)
  int source_buffers = 4;                       // v4l2: mmap buffers asked for
  // [server]
  std::vector<ListenAddress> listen = {
      {ListenAddress::Kind::kUnix, "/run/marionetted/poses.sock", "", 0, "unix:/run/marionetted/poses.sock"}};
  int max_clients = 16;
  int client_queue_kib = 256;     // per-client send queue
  unsigned socket_mode = 0660;    // of every unix socket
  double stats_interval_s = 1.0;  // 0 = no stats messages
  // [pipeline]
  int window_frames = 60;
  int ring_frames = 90;
  int particles = 160;
  bool smooth = true;
  int recalibrate_after_lost = 90;
  // [model]
  std::string model_load;  // start tracking with this model.json; empty = calibrate
  std::string model_save;  // where {"cmd":"save_model"} writes; empty = refuse that command
  bool model_autosave = false;
  // [log]
  LogLevel log_level = LogLevel::kInfo;

  std::string source_file;  // the config file this came from, "" when none
};

/// Parses INI text into *cfg: the keys it sets replace those in *cfg, the others keep
/// their value. On error *cfg is untouched, and *error is "NAME:LINE: [section] key:
/// reason" (or "NAME:LINE: reason" for a line that is not a key), NAME being `name`.
bool parse_config_text(const std::string& text, const std::string& name, DaemonOptions* cfg, std::string* error);

/// Reads and parses `path` (as parse_config_text, NAME = path) and sets cfg->source_file.
/// An unreadable file gives "PATH: cannot open (reason)".
bool load_config_file(const std::string& path, DaemonOptions* cfg, std::string* error);

/// Applies one command-line override "section.key=value" (e.g. "pipeline.particles=200"),
/// parsed by the same code as the file. The error names the option: "--pipeline.particles:
/// 1 is out of range 2..100000". A later override of the same key wins; "server.listen"
/// replaces the whole list.
bool apply_override(const std::string& assignment, DaemonOptions* cfg, std::string* error);

/// Parses one listen address (see ListenAddress). A unix PATH is non-empty and shorter
/// than 108 bytes (sockaddr_un); a tcp HOST is an IPv4/IPv6 literal or "localhost".
bool parse_listen(const std::string& text, ListenAddress* out, std::string* error);

/// Parses [source] uri (see SourceUri); the reason names the accepted forms.
bool parse_source_uri(const std::string& text, SourceUri* out, std::string* error);

/// Checks a complete configuration, after the file and every override: a source is set,
/// every value is in its range (also for configs built in code), the listen addresses are
/// distinct, [model] autosave has a [model] save path, a replay's wait_clients can be
/// reached. Keys that only matter for replay are not checked for other sources. Returns ""
/// when fine, else the first problem, naming the key(s).
std::string validate_config(const DaemonOptions& cfg);

/// The names ("section.key") of the keys whose values differ between the two configs and
/// that a SIGHUP cannot apply to the running daemon, in file order. Live keys: log.level,
/// server.stats_interval_s, server.max_clients, server.client_queue_kib (new clients get
/// the new size), pipeline.smooth, model.save, model.autosave.
std::vector<std::string> keys_needing_restart(const DaemonOptions& old_cfg, const DaemonOptions& new_cfg);

/// The config as INI text, every key in file order; parse_config_text reads it back to
/// the same values as long as each line fits inih's 199 bytes (a value read from a file
/// can come back 2 bytes longer: "key=value" is written "key = value"). For logging the
/// effective configuration and for tests.
std::string format_config(const DaemonOptions& cfg);

}  // namespace mn::daemon
