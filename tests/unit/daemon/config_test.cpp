// SPDX-License-Identifier: Apache-2.0
// marionetted's config file and overrides: every key's range refused with the exact file
// and line, what inih would silently accept refused too, the example file valid and
// equal to the defaults, listen addresses, SIGHUP's restart list.
#include "firmware_app/config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace mn::daemon {
namespace {

// The smallest valid file: a source, then whatever the test adds from line 4 on.
const std::string kHead = "[source]\nuri = v4l2:/dev/video0\n\n";

std::string ParseError(const std::string& text) {
  DaemonOptions cfg;
  std::string error;
  EXPECT_FALSE(parse_config_text(text, "t.conf", &cfg, &error)) << text;
  return error;
}

DaemonOptions ParseOk(const std::string& text) {
  DaemonOptions cfg;
  std::string error;
  EXPECT_TRUE(parse_config_text(text, "t.conf", &cfg, &error)) << error << "\n" << text;
  return cfg;
}

TEST(Config, DefaultsAreTheDocumentedOnes) {
  const DaemonOptions c;
  EXPECT_EQ(c.source_uri, "");
  EXPECT_EQ(c.source_loop, 1);
  EXPECT_EQ(c.source_wait_clients, 0);
  EXPECT_EQ(c.source_fps, 30.0);
  ASSERT_EQ(c.listen.size(), 1u);
  EXPECT_EQ(c.listen[0].kind, ListenAddress::Kind::kUnix);
  EXPECT_EQ(c.listen[0].path, "/run/marionetted/poses.sock");
  EXPECT_EQ(c.listen[0].text, "unix:/run/marionetted/poses.sock");
  EXPECT_EQ(c.max_clients, 16);
  EXPECT_EQ(c.client_queue_kib, 256);
  EXPECT_EQ(c.socket_mode, 0660u);
  EXPECT_EQ(c.stats_interval_s, 1.0);
  EXPECT_EQ(c.window_frames, 60);
  EXPECT_EQ(c.ring_frames, 90);
  EXPECT_EQ(c.particles, 160);
  EXPECT_TRUE(c.smooth);
  EXPECT_EQ(c.recalibrate_after_lost, 90);
  EXPECT_EQ(c.model_load, "");
  EXPECT_EQ(c.model_save, "");
  EXPECT_FALSE(c.model_autosave);
  EXPECT_EQ(c.log_level, LogLevel::kInfo);
  EXPECT_EQ(c.source_file, "");
}

TEST(Config, TheExampleFileParsesAndHoldsTheDefaults) {
  const std::string path = std::string(MN_SOURCE_DIR) + "/firmware_app/marionetted.conf.example";
  DaemonOptions cfg;
  std::string error;
  ASSERT_TRUE(load_config_file(path, &cfg, &error)) << error;
  EXPECT_EQ(validate_config(cfg), "");
  EXPECT_EQ(cfg.source_file, path);
  DaemonOptions defaults;
  defaults.source_uri = cfg.source_uri;
  EXPECT_EQ(format_config(cfg), format_config(defaults)) << "the example must list every default";
}

TEST(Config, ReadsEveryKey) {
  const DaemonOptions c = ParseOk(
      "[source]\n"
      "uri = replay:/tmp/rec@fast\n"
      "loop = 0\n"
      "wait_clients = 2\n"
      "fps = 29.97\n"
      "[server]\n"
      "listen = unix:poses.sock, tcp:127.0.0.1:7000, tcp:[::1]:0\n"
      "max_clients = 1024\n"
      "client_queue_kib = 16\n"
      "socket_mode = 600\n"
      "stats_interval_s = 0\n"
      "[pipeline]\n"
      "window_frames = 9\n"
      "ring_frames = 1\n"
      "particles = 2\n"
      "smooth = Off\n"
      "recalibrate_after_lost = 1000000\n"
      "[model]\n"
      "load = /var/lib/m/model.json\n"
      "save = out.json\n"
      "autosave = yes\n"
      "[log]\n"
      "level = debug\n");
  EXPECT_EQ(c.source_uri, "replay:/tmp/rec@fast");
  EXPECT_EQ(c.source_loop, 0);
  EXPECT_EQ(c.source_wait_clients, 2);
  EXPECT_EQ(c.source_fps, 29.97);
  ASSERT_EQ(c.listen.size(), 3u);
  EXPECT_EQ(c.listen[0].path, "poses.sock");
  EXPECT_EQ(c.listen[1].kind, ListenAddress::Kind::kTcp);
  EXPECT_EQ(c.listen[1].host, "127.0.0.1");
  EXPECT_EQ(c.listen[1].port, 7000);
  EXPECT_EQ(c.listen[2].host, "::1");
  EXPECT_EQ(c.listen[2].port, 0);
  EXPECT_EQ(c.max_clients, 1024);
  EXPECT_EQ(c.client_queue_kib, 16);
  EXPECT_EQ(c.socket_mode, 0600u);
  EXPECT_EQ(c.stats_interval_s, 0.0);
  EXPECT_EQ(c.window_frames, 9);
  EXPECT_EQ(c.ring_frames, 1);
  EXPECT_EQ(c.particles, 2);
  EXPECT_FALSE(c.smooth);
  EXPECT_EQ(c.recalibrate_after_lost, 1000000);
  EXPECT_EQ(c.model_load, "/var/lib/m/model.json");
  EXPECT_EQ(c.model_save, "out.json");
  EXPECT_TRUE(c.model_autosave);
  EXPECT_EQ(c.log_level, LogLevel::kDebug);
  EXPECT_EQ(validate_config(c), "");
}

struct BadValue {
  const char* section;
  const char* key;
  const char* value;
  const char* reason;
};

TEST(Config, RefusesEveryOutOfRangeValueOnItsLine) {
  const BadValue cases[] = {
      {"source", "uri", "usb:0", "not a source: 'usb:0' (v4l2:/dev/videoN, libcamera:ID or replay:PATH[@fast])"},
      {"source", "uri", "v4l2:video0", "v4l2: needs a device path (v4l2:/dev/videoN)"},
      {"source", "uri", "libcamera:", "libcamera: needs a camera id (libcamera:ID)"},
      {"source", "uri", "replay:@fast", "replay: needs a frames directory or video (replay:PATH[@fast])"},
      {"source", "loop", "-1", "-1 is out of range 0..1000000"},
      {"source", "loop", "1000001", "1000001 is out of range 0..1000000"},
      {"source", "wait_clients", "1025", "1025 is out of range 0..1024"},
      {"source", "fps", "0.5", "0.5 is out of range 1..1000"},
      {"source", "fps", "1001", "1001 is out of range 1..1000"},
      {"source", "fps", "fast", "not a number: 'fast'"},
      {"source", "fps", "inf", "not a number: 'inf'"},
      {"server", "listen", "", "no address (unix:PATH or tcp:HOST:PORT, comma-separated)"},
      {"server", "listen", "unix:a,,unix:b", "empty address in the list"},
      {"server", "listen", "unix:a, unix:a", "'unix:a' is listed twice"},
      {"server", "listen", "udp:1.2.3.4:5", "'udp:1.2.3.4:5': not unix:PATH or tcp:HOST:PORT"},
      {"server", "max_clients", "0", "0 is out of range 1..1024"},
      {"server", "max_clients", "1025", "1025 is out of range 1..1024"},
      {"server", "max_clients", "abc", "not an integer: 'abc'"},
      {"server", "max_clients", "1.5", "not an integer: '1.5'"},
      {"server", "max_clients", "99999999999999999999", "'99999999999999999999' is out of range 1..1024"},
      {"server", "client_queue_kib", "15", "15 is out of range 16..65536"},
      {"server", "client_queue_kib", "65537", "65537 is out of range 16..65536"},
      {"server", "socket_mode", "1000", "1000 is out of range 0000..0777"},
      {"server", "socket_mode", "0680", "not an octal mode: '0680' (e.g. 0660)"},
      {"server", "socket_mode", "rw-rw----", "not an octal mode: 'rw-rw----' (e.g. 0660)"},
      {"server", "stats_interval_s", "0.05", "0.05 is out of range: 0 (off) or 0.1..3600"},
      {"server", "stats_interval_s", "3601", "3601 is out of range: 0 (off) or 0.1..3600"},
      {"server", "stats_interval_s", "-1", "-1 is out of range: 0 (off) or 0.1..3600"},
      {"pipeline", "window_frames", "8", "8 is out of range 9..100000"},
      {"pipeline", "window_frames", "100001", "100001 is out of range 9..100000"},
      {"pipeline", "ring_frames", "0", "0 is out of range 1..100000"},
      {"pipeline", "ring_frames", "100001", "100001 is out of range 1..100000"},
      {"pipeline", "particles", "1", "1 is out of range 2..100000"},
      {"pipeline", "particles", "100001", "100001 is out of range 2..100000"},
      {"pipeline", "smooth", "maybe", "not a boolean: 'maybe' (true/false, yes/no, on/off, 1/0)"},
      {"pipeline", "recalibrate_after_lost", "0", "0 is out of range 1..1000000"},
      {"pipeline", "recalibrate_after_lost", "1000001", "1000001 is out of range 1..1000000"},
      {"model", "autosave", "2", "not a boolean: '2' (true/false, yes/no, on/off, 1/0)"},
      {"log", "level", "error", "not a level: 'error' (err, warning, notice, info, debug)"},
      {"log", "level", "INFO", "not a level: 'INFO' (err, warning, notice, info, debug)"},
  };
  for (const BadValue& c : cases) {
    // Line 4 is the section, line 6 the key (after a comment line).
    const std::string text =
        std::string("; line 1\n; line 2\n\n") + "[" + c.section + "]\n; a comment\n" + c.key + " = " + c.value + "\n";
    EXPECT_EQ(ParseError(text), std::string("t.conf:6: [") + c.section + "] " + c.key + ": " + c.reason);
  }
}

TEST(Config, TheSpecExampleMessage) {
  const std::string text = "[source]\nuri = v4l2:/dev/video0\n\n\n[server]\n\nmax_clients = 0\n";
  DaemonOptions cfg;
  std::string error;
  ASSERT_FALSE(parse_config_text(text, "marionetted.conf", &cfg, &error));
  EXPECT_EQ(error, "marionetted.conf:7: [server] max_clients: 0 is out of range 1..1024");
}

TEST(Config, RefusesUnknownSectionsAndKeys) {
  EXPECT_EQ(ParseError(kHead + "[server]\nmaxclients = 3\n"),
            "t.conf:5: [server] maxclients: unknown key (known: listen, max_clients, client_queue_kib, socket_mode, "
            "stats_interval_s)");
  EXPECT_EQ(ParseError(kHead + "[foo]\nbar = 1\n"),
            "t.conf:4: unknown section [foo] (known: source, server, pipeline, model, log)");
  // Even with nothing in it: a misspelt section is a typo to report.
  EXPECT_EQ(ParseError(kHead + "[sever]\n"),
            "t.conf:4: unknown section [sever] (known: source, server, pipeline, model, log)");
  EXPECT_EQ(ParseError("uri = v4l2:/dev/video0\n"), "t.conf:1: uri: key before any [section]");
  // A key of one section under another.
  EXPECT_EQ(ParseError(kHead + "[server]\nparticles = 100\n"),
            "t.conf:5: [server] particles: unknown key (known: listen, max_clients, client_queue_kib, socket_mode, "
            "stats_interval_s)");
}

TEST(Config, ReportsSyntaxErrorsOnTheirLine) {
  EXPECT_EQ(ParseError(kHead + "[server\n"), "t.conf:4: syntax error (not [section], key = value or a comment)");
  EXPECT_EQ(ParseError(kHead + "[server]\nmax_clients 3\n"),
            "t.conf:5: syntax error (not [section], key = value or a comment)");
  // The first error wins, whatever comes after it.
  EXPECT_EQ(ParseError(kHead + "[server]\nnonsense\n[foo]\nmax_clients = 0\n"),
            "t.conf:5: syntax error (not [section], key = value or a comment)");
  EXPECT_EQ(ParseError(kHead + "[server]\nmax_clients = 0\nnonsense\n"),
            "t.conf:5: [server] max_clients: 0 is out of range 1..1024");
}

TEST(Config, RefusesWhatInihWouldMisread) {
  // Debian's inih allows multi-line values: this line would silently replace the uri.
  EXPECT_EQ(ParseError(kHead + "[server]\nlisten = unix:/a\n  tcp:0.0.0.0:80\n"),
            "t.conf:6: indented line: keys and [sections] start in column 1 (inih would read this line as part of the "
            "previous value)");
  EXPECT_EQ(ParseError(kHead + "  [server]\n"),
            "t.conf:4: indented line: keys and [sections] start in column 1 (inih would read this line as part of the "
            "previous value)");
  // Any white space inih skips, not only blanks.
  EXPECT_EQ(ParseError(kHead + "[server]\nmax_clients = 4\n\vmax_clients = 5\n"),
            "t.conf:6: indented line: keys and [sections] start in column 1 (inih would read this line as part of the "
            "previous value)");
  EXPECT_EQ(ParseError(kHead + "[model]\nsave =;x\n"),
            "t.conf:5: [model] save: a value cannot start with ';' (written back, it would read as a comment)");
  EXPECT_EQ(ParseError(kHead + "[server] max_clients = 4\n"), "t.conf:4: text after [server]: 'max_clients = 4'");
  EXPECT_EQ(ParseError(kHead + "[server]\nmax_clients = 4 # four\n"),
            "t.conf:5: [server] max_clients: '#' does not start a comment after a value (';' does): '4 # four'");
  EXPECT_EQ(ParseError(kHead + "[model]\nsave = # none\n"),
            "t.conf:5: [model] save: '#' does not start a comment after a value (';' does): '# none'");
  EXPECT_EQ(ParseError(kHead + "[model]\nsave = \"/tmp/m.json\"\n"),
            "t.conf:5: [model] save: quotes would be part of the value: write it without them");
  EXPECT_EQ(ParseError(kHead + "[server]\nmax_clients = 4\nmax_clients = 5\n"),
            "t.conf:6: [server] max_clients: already set on line 5");
  EXPECT_EQ(ParseError(kHead + "[model]\nsave = /tmp/" + std::string(300, 'x') + "\n"),
            "t.conf:5: line is longer than 199 bytes");
  EXPECT_EQ(ParseError(kHead + "[model]\nsave = a" + std::string(1, '\0') + "b\n"), "t.conf:5: NUL byte in the line");
}

TEST(Config, AcceptsCommentsBomCrlfAndColons) {
  const DaemonOptions c = ParseOk(
      "\xEF\xBB\xBF; a comment\r\n"
      "# another\r\n"
      "   ; an indented comment\r\n"
      "\r\n"
      "[source] ; trailing comment\r\n"
      "uri: replay:/x;y\r\n"
      "fps = 25 ; inline comment\r\n"
      "[pipeline]\r\n"
      "particles=200\r\n"
      "[model]\r\n"
      "save =\r\n");
  EXPECT_EQ(c.source_uri, "replay:/x;y");  // ';' starts a comment only after a space
  EXPECT_EQ(c.source_fps, 25.0);
  EXPECT_EQ(c.particles, 200);
  EXPECT_EQ(c.model_save, "");
  // A line of exactly 199 bytes still fits inih's buffer.
  const std::string save = "save = /" + std::string(199 - 8, 'p');
  ASSERT_EQ(save.size(), 199u);
  EXPECT_EQ(ParseOk(kHead + "[model]\n" + save + "\n").model_save.size(), 199u - 7);
}

TEST(Config, AFailedParseLeavesTheConfigAlone) {
  DaemonOptions cfg;
  cfg.particles = 321;
  std::string error;
  EXPECT_FALSE(parse_config_text("[pipeline]\nparticles = 500\nwindow_frames = 1\n", "t.conf", &cfg, &error));
  EXPECT_EQ(cfg.particles, 321);
  // Keys the text does not set keep their value.
  ASSERT_TRUE(parse_config_text("[pipeline]\nwindow_frames = 30\n", "t.conf", &cfg, &error)) << error;
  EXPECT_EQ(cfg.particles, 321);
  EXPECT_EQ(cfg.window_frames, 30);
}

TEST(Config, LoadsFilesAndNamesTheUnreadable) {
  DaemonOptions cfg;
  std::string error;
  EXPECT_FALSE(load_config_file("/nonexistent/marionetted.conf", &cfg, &error));
  EXPECT_EQ(error, "/nonexistent/marionetted.conf: cannot open (No such file or directory)");
  EXPECT_FALSE(load_config_file("/", &cfg, &error));
  EXPECT_EQ(error, "/: cannot open (Is a directory)");

  const std::string path =
      (std::filesystem::temp_directory_path() / ("mn_config_test_" + std::to_string(getpid()) + ".conf")).string();
  std::ofstream(path) << kHead << "[pipeline]\nparticles = 0\n";
  EXPECT_FALSE(load_config_file(path, &cfg, &error));
  EXPECT_EQ(error, path + ":5: [pipeline] particles: 0 is out of range 2..100000");
  std::ofstream(path) << kHead << "[pipeline]\nparticles = 7\n";
  ASSERT_TRUE(load_config_file(path, &cfg, &error)) << error;
  EXPECT_EQ(cfg.particles, 7);
  EXPECT_EQ(cfg.source_file, path);
  std::filesystem::remove(path);
}

TEST(Config, OverridesUseTheSameParsers) {
  DaemonOptions cfg;
  std::string error;
  ASSERT_TRUE(apply_override("pipeline.particles=200", &cfg, &error)) << error;
  EXPECT_EQ(cfg.particles, 200);
  ASSERT_TRUE(apply_override("source.uri = replay:/r", &cfg, &error)) << error;
  EXPECT_EQ(cfg.source_uri, "replay:/r");
  ASSERT_TRUE(apply_override("server.listen=tcp:0.0.0.0:7000,unix:/tmp/p.sock", &cfg, &error)) << error;
  ASSERT_EQ(cfg.listen.size(), 2u);  // replaced, not appended
  EXPECT_EQ(cfg.listen[0].port, 7000);
  ASSERT_TRUE(apply_override("model.save=", &cfg, &error)) << error;
  EXPECT_EQ(cfg.model_save, "");
  ASSERT_TRUE(apply_override("log.level=warning", &cfg, &error)) << error;
  EXPECT_EQ(cfg.log_level, LogLevel::kWarning);

  const DaemonOptions before = cfg;
  EXPECT_FALSE(apply_override("pipeline.particles=1", &cfg, &error));
  EXPECT_EQ(error, "--pipeline.particles: 1 is out of range 2..100000");
  EXPECT_FALSE(apply_override("pipeline.particle=100", &cfg, &error));
  EXPECT_EQ(error,
            "--pipeline.particle: unknown key (known in [pipeline]: window_frames, ring_frames, particles, smooth, "
            "recalibrate_after_lost)");
  EXPECT_FALSE(apply_override("foo.bar=1", &cfg, &error));
  EXPECT_EQ(error, "--foo.bar: unknown section [foo] (known: source, server, pipeline, model, log)");
  EXPECT_FALSE(apply_override("particles=1", &cfg, &error));
  EXPECT_EQ(error, "--particles: expected section.key=value, e.g. pipeline.particles=200");
  EXPECT_FALSE(apply_override("pipeline.particles", &cfg, &error));
  EXPECT_EQ(error, "--pipeline.particles: expected section.key=value, e.g. pipeline.particles=200");
  EXPECT_FALSE(apply_override("server.max_clients=lots", &cfg, &error));
  EXPECT_EQ(error, "--server.max_clients: not an integer: 'lots'");
  EXPECT_EQ(format_config(cfg), format_config(before));
}

TEST(Config, ParsesGoodListenAddresses) {
  struct Good {
    const char* text;
    ListenAddress::Kind kind;
    const char* path_or_host;
    int port;
  };
  const Good cases[] = {
      {"unix:/run/marionetted/poses.sock", ListenAddress::Kind::kUnix, "/run/marionetted/poses.sock", 0},
      {"unix:poses.sock", ListenAddress::Kind::kUnix, "poses.sock", 0},
      {"  unix:./p  ", ListenAddress::Kind::kUnix, "./p", 0},
      {"tcp:127.0.0.1:7000", ListenAddress::Kind::kTcp, "127.0.0.1", 7000},
      {"tcp:0.0.0.0:0", ListenAddress::Kind::kTcp, "0.0.0.0", 0},
      {"tcp:localhost:65535", ListenAddress::Kind::kTcp, "localhost", 65535},
      {"tcp:[::1]:7000", ListenAddress::Kind::kTcp, "::1", 7000},
      {"tcp:[::]:80", ListenAddress::Kind::kTcp, "::", 80},
      {"tcp:[fe80::1:2]:00080", ListenAddress::Kind::kTcp, "fe80::1:2", 80},
  };
  for (const Good& g : cases) {
    ListenAddress a;
    std::string error;
    ASSERT_TRUE(parse_listen(g.text, &a, &error)) << g.text << ": " << error;
    EXPECT_EQ(a.kind, g.kind) << g.text;
    EXPECT_EQ(a.kind == ListenAddress::Kind::kUnix ? a.path : a.host, g.path_or_host);
    EXPECT_EQ(a.port, g.port) << g.text;
    EXPECT_EQ(a.text, std::string(g.text).substr(
                          std::string(g.text).find_first_not_of(' '),
                          std::string(g.text).find_last_not_of(' ') - std::string(g.text).find_first_not_of(' ') + 1));
  }
  ListenAddress a;
  std::string error;
  EXPECT_TRUE(parse_listen("unix:/" + std::string(106, 'x'), &a, &error)) << error;  // 107 bytes + NUL fit
}

TEST(Config, RefusesBadListenAddresses) {
  struct Bad {
    std::string text;
    const char* reason;
  };
  const Bad cases[] = {
      {"", "'': empty address (unix:PATH or tcp:HOST:PORT)"},
      {"unix:", "'unix:': unix: needs a socket path"},
      {"unix:@abstract", "'unix:@abstract': abstract sockets ('@') are not supported: give a file path"},
      {"unix:/" + std::string(107, 'x'), "the path is 108 bytes, a unix socket's can be at most 107"},
      {"tcp:127.0.0.1", "'tcp:127.0.0.1': no :PORT after the host (tcp:HOST:PORT)"},
      {"tcp:127.0.0.1:", "'tcp:127.0.0.1:': port '' is not a number 0..65535"},
      {"tcp:127.0.0.1:65536", "'tcp:127.0.0.1:65536': port '65536' is not a number 0..65535"},
      {"tcp:127.0.0.1:-1", "'tcp:127.0.0.1:-1': port '-1' is not a number 0..65535"},
      {"tcp:127.0.0.1:http", "'tcp:127.0.0.1:http': port 'http' is not a number 0..65535"},
      {"tcp::7000", "'tcp::7000': no host (tcp:HOST:PORT; 0.0.0.0 or [::] for every interface)"},
      {"tcp:example.com:80",
       "'tcp:example.com:80': host 'example.com' is not an IPv4 address or localhost (IPv6: tcp:[ADDRESS]:PORT)"},
      {"tcp:256.0.0.1:80",
       "'tcp:256.0.0.1:80': host '256.0.0.1' is not an IPv4 address or localhost (IPv6: tcp:[ADDRESS]:PORT)"},
      {"tcp:::1:80", "'tcp:::1:80': an IPv6 address goes in brackets: tcp:[ADDRESS]:PORT"},
      {"tcp:[::1:80", "'tcp:[::1:80': no ']' after the IPv6 address"},
      {"tcp:[::1]80", "'tcp:[::1]80': no :PORT after the host (tcp:HOST:PORT)"},
      {"tcp:[1.2.3.4]:80", "'tcp:[1.2.3.4]:80': not an IPv6 address: '1.2.3.4'"},
      {"ws://0.0.0.0:80", "'ws://0.0.0.0:80': not unix:PATH or tcp:HOST:PORT"},
  };
  for (const Bad& b : cases) {
    ListenAddress a;
    std::string error;
    EXPECT_FALSE(parse_listen(b.text, &a, &error)) << b.text;
    EXPECT_NE(error.find(b.reason), std::string::npos) << b.text << " -> " << error;
  }
}

TEST(Config, ParsesSourceUris) {
  SourceUri s;
  std::string error;
  ASSERT_TRUE(parse_source_uri("v4l2:/dev/video2", &s, &error)) << error;
  EXPECT_EQ(s.kind, SourceUri::Kind::kV4l2);
  EXPECT_EQ(s.target, "/dev/video2");
  ASSERT_TRUE(parse_source_uri("libcamera:/base/soc/i2c0mux/i2c@1/imx219@10", &s, &error)) << error;
  EXPECT_EQ(s.kind, SourceUri::Kind::kLibcamera);
  EXPECT_EQ(s.target, "/base/soc/i2c0mux/i2c@1/imx219@10");
  ASSERT_TRUE(parse_source_uri("replay:/rec/frames@fast", &s, &error)) << error;
  EXPECT_EQ(s.kind, SourceUri::Kind::kReplay);
  EXPECT_EQ(s.target, "/rec/frames");
  EXPECT_TRUE(s.fast);
  ASSERT_TRUE(parse_source_uri("replay:clip@home.mp4", &s, &error)) << error;
  EXPECT_EQ(s.target, "clip@home.mp4");
  EXPECT_FALSE(s.fast);
  EXPECT_FALSE(parse_source_uri("/dev/video0", &s, &error));
}

TEST(Config, ValidatesTheWholeConfig) {
  DaemonOptions cfg;
  EXPECT_EQ(validate_config(cfg), "no source: set [source] uri in the config file, or pass --source");
  cfg.source_uri = "v4l2:/dev/video0";
  EXPECT_EQ(validate_config(cfg), "");

  DaemonOptions c = cfg;
  c.model_autosave = true;
  EXPECT_EQ(validate_config(c), "[model] autosave: true needs [model] save (where to write the model)");
  c.model_save = "/var/lib/marionetted/model.json";
  EXPECT_EQ(validate_config(c), "");

  // wait_clients matters for replay only.
  c = cfg;
  c.source_wait_clients = 17;
  EXPECT_EQ(validate_config(c), "");
  c.source_uri = "replay:/rec";
  EXPECT_EQ(validate_config(c), "[source] wait_clients: 17 clients can never connect with [server] max_clients = 16");
  c.max_clients = 17;
  EXPECT_EQ(validate_config(c), "");

  // A config built in code meets the file's ranges.
  c = cfg;
  c.particles = 1;
  EXPECT_EQ(validate_config(c), "[pipeline] particles: 1 is out of range 2..100000");
  c = cfg;
  c.socket_mode = 01777;
  EXPECT_EQ(validate_config(c), "[server] socket_mode: 1777 is out of range 0000..0777");
  c = cfg;
  c.listen.clear();
  EXPECT_EQ(validate_config(c), "[server] listen: no address (unix:PATH or tcp:HOST:PORT, comma-separated)");
  c = cfg;
  c.source_uri = "usb:1";
  EXPECT_EQ(validate_config(c),
            "[source] uri: not a source: 'usb:1' (v4l2:/dev/videoN, libcamera:ID or replay:PATH[@fast])");
}

TEST(Config, KnowsWhichKeysNeedARestart) {
  DaemonOptions old_cfg;
  old_cfg.source_uri = "v4l2:/dev/video0";
  DaemonOptions live = old_cfg;
  live.log_level = LogLevel::kDebug;
  live.stats_interval_s = 5;
  live.max_clients = 3;
  live.client_queue_kib = 1024;
  live.smooth = false;
  live.model_save = "/tmp/m.json";
  live.model_autosave = true;
  live.source_file = "/etc/other.conf";  // not a key
  EXPECT_TRUE(keys_needing_restart(old_cfg, live).empty());

  DaemonOptions changed = live;
  changed.source_uri = "v4l2:/dev/video1";
  changed.source_loop = 2;
  changed.source_wait_clients = 1;
  changed.source_fps = 60;
  changed.listen.pop_back();
  changed.socket_mode = 0600;
  changed.window_frames = 30;
  changed.ring_frames = 45;
  changed.particles = 300;
  changed.recalibrate_after_lost = 10;
  changed.model_load = "/tmp/m.json";
  EXPECT_EQ(keys_needing_restart(old_cfg, changed),
            (std::vector<std::string>{"source.uri", "source.loop", "source.wait_clients", "source.fps", "server.listen",
                                      "server.socket_mode", "pipeline.window_frames", "pipeline.ring_frames",
                                      "pipeline.particles", "pipeline.recalibrate_after_lost", "model.load"}));
  EXPECT_TRUE(keys_needing_restart(changed, changed).empty());
}

TEST(Config, FormatsWhatItReadsBack) {
  DaemonOptions cfg;
  std::string error;
  for (const char* o :
       {"source.uri=replay:/r@fast", "source.fps=29.97", "server.listen=unix:a, tcp:[::1]:9", "server.socket_mode=0600",
        "server.stats_interval_s=0.25", "pipeline.smooth=no", "model.save=/tmp/x.json", "log.level=err"})
    ASSERT_TRUE(apply_override(o, &cfg, &error)) << error;
  const std::string text = format_config(cfg);
  DaemonOptions back;
  ASSERT_TRUE(parse_config_text(text, "formatted", &back, &error)) << error << "\n" << text;
  EXPECT_EQ(format_config(back), text);
  EXPECT_EQ(back.source_fps, 29.97);
  EXPECT_EQ(back.stats_interval_s, 0.25);
  EXPECT_EQ(back.socket_mode, 0600u);
  EXPECT_NE(text.find("[server]\nlisten = unix:a, tcp:[::1]:9\n"), std::string::npos) << text;
  EXPECT_NE(text.find("load =\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace mn::daemon
