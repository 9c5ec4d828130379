// SPDX-License-Identifier: Apache-2.0
// marionetted's configuration (see config.h). inih splits the file into sections and
// key = value pairs; a table of keys gives each key its one parser, its range and its
// SIGHUP behaviour. Our own line reader feeds inih, so we know the line every error is
// on and can refuse what inih would silently accept (indented continuation lines, text
// after "[section]", over-long lines it would split in two, NUL bytes).
#include "firmware_app/config.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <ini.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace mn::daemon {
namespace {

constexpr std::size_t kUnixPathMax = 108;  // sizeof(sockaddr_un::sun_path), NUL included

std::string_view trim(std::string_view s) {
  const char* space = " \t\r\n\f\v";
  const std::size_t first = s.find_first_not_of(space);
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(space) - first + 1);
}

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

// Values echoed in messages are cut, so that a pasted blob does not flood the log.
std::string quoted(std::string_view v) {
  constexpr std::size_t kMax = 60;
  if (v.size() > kMax) return "'" + std::string(v.substr(0, kMax - 3)) + "...'";
  return "'" + std::string(v) + "'";
}

std::string format_double(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

bool parse_integer(const std::string& v, long long lo, long long hi, long long* out, std::string* why) {
  long long x = 0;
  const char* end = v.data() + v.size();
  const auto r = std::from_chars(v.data(), end, x);
  const std::string range = " is out of range " + std::to_string(lo) + ".." + std::to_string(hi);
  if (v.empty() || r.ptr != end || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
    *why = "not an integer: " + quoted(v);
    return false;
  }
  if (r.ec == std::errc::result_out_of_range) {
    *why = quoted(v) + range;
    return false;
  }
  if (x < lo || x > hi) {
    *why = std::to_string(x) + range;
    return false;
  }
  *out = x;
  return true;
}

bool parse_number(const std::string& v, double* out, std::string* why) {
  double x = 0;
  const char* end = v.data() + v.size();
  const auto r = std::from_chars(v.data(), end, x);
  if (v.empty() || r.ptr != end || r.ec != std::errc() || !std::isfinite(x)) {
    *why = "not a number: " + quoted(v);
    return false;
  }
  *out = x;
  return true;
}

bool parse_bool(const std::string& v, bool* out, std::string* why) {
  std::string lower;
  for (char c : v) lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  for (const char* t : {"true", "yes", "on", "1"})
    if (lower == t) return *out = true, true;
  for (const char* f : {"false", "no", "off", "0"})
    if (lower == f) return *out = false, true;
  *why = "not a boolean: " + quoted(v) + " (true/false, yes/no, on/off, 1/0)";
  return false;
}

// ---- the keys -------------------------------------------------------------------------

using Setter = bool (*)(const std::string& value, DaemonOptions* cfg, std::string* why);
using Getter = std::string (*)(const DaemonOptions& cfg);

struct Key {
  const char* section;
  const char* name;
  bool live;  // a SIGHUP can apply a change without a restart
  Setter set;
  Getter get;
};

template <int DaemonOptions::*M, int Lo, int Hi>
bool set_int(const std::string& v, DaemonOptions* c, std::string* why) {
  long long x = 0;
  if (!parse_integer(v, Lo, Hi, &x, why)) return false;
  c->*M = static_cast<int>(x);
  return true;
}
template <int DaemonOptions::*M>
std::string get_int(const DaemonOptions& c) {
  return std::to_string(c.*M);
}

template <bool DaemonOptions::*M>
bool set_bool(const std::string& v, DaemonOptions* c, std::string* why) {
  return parse_bool(v, &(c->*M), why);
}
template <bool DaemonOptions::*M>
std::string get_bool(const DaemonOptions& c) {
  return c.*M ? "true" : "false";
}

// Model paths: any text, empty meaning "none".
template <std::string DaemonOptions::*M>
bool set_string(const std::string& v, DaemonOptions* c, std::string* why) {
  if (v.find('\0') != std::string::npos) {
    *why = "holds a NUL byte";
    return false;
  }
  c->*M = v;
  return true;
}
template <std::string DaemonOptions::*M>
std::string get_string(const DaemonOptions& c) {
  return c.*M;
}

bool set_source_uri(const std::string& v, DaemonOptions* c, std::string* why) {
  SourceUri parsed;
  if (!v.empty() && !parse_source_uri(v, &parsed, why)) return false;
  c->source_uri = v;  // empty: required later (validate_config), e.g. from --source
  return true;
}

bool set_fps(const std::string& v, DaemonOptions* c, std::string* why) {
  double x = 0;
  if (!parse_number(v, &x, why)) return false;
  if (x < 1 || x > 1000) {
    *why = v + " is out of range 1..1000";
    return false;
  }
  c->source_fps = x;
  return true;
}
std::string get_fps(const DaemonOptions& c) { return format_double(c.source_fps); }

bool set_source_format(const std::string& v, DaemonOptions* c, std::string* why) {
  for (const char* f : {"auto", "YUYV", "NV12", "GREY", "MJPEG"})
    if (v == f) {
      c->source_format = v;
      return true;
    }
  *why = "not a capture format: " + quoted(v) + " (auto, YUYV, NV12, GREY, MJPEG)";
  return false;
}

bool set_stats_interval(const std::string& v, DaemonOptions* c, std::string* why) {
  double x = 0;
  if (!parse_number(v, &x, why)) return false;
  if (x != 0 && (x < 0.1 || x > 3600)) {
    *why = v + " is out of range: 0 (off) or 0.1..3600";
    return false;
  }
  c->stats_interval_s = x;
  return true;
}
std::string get_stats_interval(const DaemonOptions& c) { return format_double(c.stats_interval_s); }

bool set_socket_mode(const std::string& v, DaemonOptions* c, std::string* why) {
  // Octal as chmod(1) takes it; setuid/setgid/sticky bits mean nothing on a socket.
  if (v.empty() || v.size() > 4 || v.find_first_not_of("01234567") != std::string::npos) {
    *why = "not an octal mode: " + quoted(v) + " (e.g. 0660)";
    return false;
  }
  const unsigned mode = static_cast<unsigned>(std::stoul(v, nullptr, 8));
  if (mode > 0777) {
    *why = v + " is out of range 0000..0777";
    return false;
  }
  c->socket_mode = mode;
  return true;
}
std::string get_socket_mode(const DaemonOptions& c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04o", c.socket_mode);
  return buf;
}

bool set_listen(const std::string& v, DaemonOptions* c, std::string* why) {
  std::vector<ListenAddress> list;
  std::string_view rest = v;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string item(trim(rest.substr(0, comma)));
    if (item.empty()) {
      *why = trim(v).empty() ? "no address (unix:PATH or tcp:HOST:PORT, comma-separated)" : "empty address in the list";
      return false;
    }
    ListenAddress a;
    if (!parse_listen(item, &a, why)) return false;
    for (const ListenAddress& b : list)
      if (a.kind == b.kind && a.path == b.path && a.host == b.host && a.port == b.port) {
        *why = quoted(a.text) + " is listed twice";
        return false;
      }
    list.push_back(std::move(a));
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  c->listen = std::move(list);
  return true;
}
std::string get_listen(const DaemonOptions& c) {
  std::string s;
  for (const ListenAddress& a : c.listen) s += (s.empty() ? "" : ", ") + a.text;
  return s;
}

constexpr LogLevel kLevels[] = {LogLevel::kErr, LogLevel::kWarning, LogLevel::kNotice, LogLevel::kInfo,
                                LogLevel::kDebug};

bool set_log_level(const std::string& v, DaemonOptions* c, std::string* why) {
  for (LogLevel l : kLevels)
    if (v == log_level_name(l)) {
      c->log_level = l;
      return true;
    }
  *why = "not a level: " + quoted(v) + " (err, warning, notice, info, debug)";
  return false;
}
std::string get_log_level(const DaemonOptions& c) { return log_level_name(c.log_level); }

using C = DaemonOptions;
// File order; marionetted.conf.example follows it.
constexpr Key kKeys[] = {
    {"source", "uri", false, set_source_uri, get_string<&C::source_uri>},
    {"source", "loop", false, set_int<&C::source_loop, 0, 1000000>, get_int<&C::source_loop>},
    {"source", "wait_clients", false, set_int<&C::source_wait_clients, 0, 1024>, get_int<&C::source_wait_clients>},
    {"source", "fps", false, set_fps, get_fps},
    {"source", "format", false, set_source_format, get_string<&C::source_format>},
    {"source", "width", false, set_int<&C::source_width, 16, 8192>, get_int<&C::source_width>},
    {"source", "height", false, set_int<&C::source_height, 16, 8192>, get_int<&C::source_height>},
    {"source", "buffers", false, set_int<&C::source_buffers, 2, 32>, get_int<&C::source_buffers>},
    {"server", "listen", false, set_listen, get_listen},
    {"server", "max_clients", true, set_int<&C::max_clients, 1, 1024>, get_int<&C::max_clients>},
    {"server", "client_queue_kib", true, set_int<&C::client_queue_kib, 16, 65536>, get_int<&C::client_queue_kib>},
    {"server", "socket_mode", false, set_socket_mode, get_socket_mode},
    {"server", "stats_interval_s", true, set_stats_interval, get_stats_interval},
    {"pipeline", "window_frames", false, set_int<&C::window_frames, 9, 100000>, get_int<&C::window_frames>},
    {"pipeline", "ring_frames", false, set_int<&C::ring_frames, 1, 100000>, get_int<&C::ring_frames>},
    {"pipeline", "particles", false, set_int<&C::particles, 2, 100000>, get_int<&C::particles>},
    {"pipeline", "smooth", true, set_bool<&C::smooth>, get_bool<&C::smooth>},
    {"pipeline", "recalibrate_after_lost", false, set_int<&C::recalibrate_after_lost, 1, 1000000>,
     get_int<&C::recalibrate_after_lost>},
    {"model", "load", false, set_string<&C::model_load>, get_string<&C::model_load>},
    {"model", "save", true, set_string<&C::model_save>, get_string<&C::model_save>},
    {"model", "autosave", true, set_bool<&C::model_autosave>, get_bool<&C::model_autosave>},
    {"log", "level", true, set_log_level, get_log_level},
};
constexpr std::size_t kKeyCount = sizeof kKeys / sizeof kKeys[0];
constexpr const char* kSections[] = {"source", "server", "pipeline", "model", "log"};

bool known_section(std::string_view s) {
  for (const char* k : kSections)
    if (s == k) return true;
  return false;
}

std::string known_sections() {
  std::string s;
  for (const char* k : kSections) s += std::string(s.empty() ? "" : ", ") + k;
  return s;
}

std::string known_keys(std::string_view section) {
  std::string s;
  for (const Key& k : kKeys)
    if (section == k.section) s += std::string(s.empty() ? "" : ", ") + k.name;
  return s;
}

// The key's index in kKeys, or -1.
int find_key(std::string_view section, std::string_view name) {
  for (std::size_t i = 0; i < kKeyCount; ++i)
    if (section == kKeys[i].section && name == kKeys[i].name) return static_cast<int>(i);
  return -1;
}

// ---- the file -------------------------------------------------------------------------

struct ParseState {
  const std::string* text = nullptr;
  std::size_t pos = 0;
  int line = 0;  // the line inih is working on: it asks for a line, then handles it
  DaemonOptions cfg;
  int set_on_line[kKeyCount] = {};
  int error_line = 0;  // the first problem we found ourselves, 0 = none
  std::string error;
};

void fail(ParseState* st, std::string reason) {
  if (st->error_line) return;
  st->error_line = st->line;
  st->error = std::move(reason);
}

// What inih would misread or skip is refused here, before inih sees the line.
bool check_line(ParseState* st, std::string_view line) {
  const std::string_view content = trim(line);
  if (content.empty() || content[0] == ';' || content[0] == '#') return true;
  if (std::isspace(static_cast<unsigned char>(line[0]))) {  // what inih's lskip() skips
    fail(st,
         "indented line: keys and [sections] start in column 1 (inih would read this line as part of the "
         "previous value)");
    return false;
  }
  if (content[0] != '[') return true;
  const std::size_t close = content.find(']');
  if (close == std::string_view::npos) return true;  // inih reports it as a syntax error
  const std::string_view section = content.substr(1, close - 1);
  const std::string_view after = trim(content.substr(close + 1));
  if (!after.empty() && after[0] != ';' && after[0] != '#') {
    fail(st, "text after [" + std::string(section) + "]: " + quoted(after));
    return false;
  }
  if (!known_section(section)) {
    fail(st, "unknown section [" + std::string(section) + "] (known: " + known_sections() + ")");
    return false;
  }
  return true;
}

char* read_line(char* buf, int size, void* stream) {
  auto* st = static_cast<ParseState*>(stream);
  // Only the first error is reported: once we have one, the rest of the file is moot.
  if (st->error_line || st->pos >= st->text->size()) return nullptr;
  std::size_t end = st->text->find('\n', st->pos);
  if (end == std::string::npos) end = st->text->size();
  std::string_view line(st->text->data() + st->pos, end - st->pos);
  st->pos = end + 1;
  ++st->line;
  if (st->line == 1 && starts_with(line, "\xEF\xBB\xBF")) line.remove_prefix(3);
  if (line.find('\0') != std::string_view::npos) {
    fail(st, "NUL byte in the line");
    return nullptr;
  }
  // inih would cut a longer line in two and read the rest as a line of its own.
  if (size < 1 || line.size() > static_cast<std::size_t>(size) - 1) {
    fail(st, "line is longer than " + std::to_string(size - 1) + " bytes");
    return nullptr;
  }
  if (!check_line(st, line)) return nullptr;
  std::memcpy(buf, line.data(), line.size());
  buf[line.size()] = '\0';
  return buf;
}

// A value that says something other than the writer meant, or that would not read back
// the same from format_config(): the reason, else "".
std::string misread_value(const std::string& value) {
  if (value.empty()) return "";
  if (value[0] == '"' || value[0] == '\'') return "quotes would be part of the value: write it without them";
  if (value[0] == ';') return "a value cannot start with ';' (written back, it would read as a comment)";
  if (value[0] == '#' || value.find(" #") != std::string::npos || value.find("\t#") != std::string::npos)
    return "'#' does not start a comment after a value (';' does): " + quoted(value);
  return "";
}

bool handle_key(ParseState* st, const char* section, const char* name, const std::string& value, std::string* why) {
  const std::string where = std::string("[") + section + "] " + name + ": ";
  if (!*section) {
    *why = std::string(name) + ": key before any [section]";
    return false;
  }
  const int index = find_key(section, name);
  if (index < 0) {
    *why = where + "unknown key (known: " + known_keys(section) + ")";
    return false;
  }
  if (const std::string bad = misread_value(value); !bad.empty()) {
    *why = where + bad;
    return false;
  }
  if (const int first = st->set_on_line[index]) {
    *why = where + "already set on line " + std::to_string(first);
    return false;
  }
  std::string reason;
  if (!kKeys[index].set(value, &st->cfg, &reason)) {
    *why = where + reason;
    return false;
  }
  st->set_on_line[index] = st->line;
  return true;
}

int on_key(void* user, const char* section, const char* name, const char* value) {
  auto* st = static_cast<ParseState*>(user);
  std::string why;
  if (!handle_key(st, section, name, value ? value : "", &why)) {
    fail(st, std::move(why));
    return 0;
  }
  return 1;
}

bool set_by_option(std::string_view option, const std::string& value, DaemonOptions* cfg, std::string* error) {
  const std::size_t dot = option.find('.');
  const std::string section(option.substr(0, dot == std::string_view::npos ? 0 : dot));
  const std::string name(dot == std::string_view::npos ? option : option.substr(dot + 1));
  auto failed = [&](const std::string& reason) {
    if (error) *error = "--" + std::string(option) + ": " + reason;
    return false;
  };
  if (dot == std::string_view::npos || section.empty() || name.empty())
    return failed("expected section.key=value, e.g. pipeline.particles=200");
  if (!known_section(section)) return failed("unknown section [" + section + "] (known: " + known_sections() + ")");
  const int index = find_key(section, name);
  if (index < 0) return failed("unknown key (known in [" + section + "]: " + known_keys(section) + ")");
  std::string reason;
  if (!kKeys[index].set(value, cfg, &reason)) return failed(reason);
  return true;
}

}  // namespace

const char* log_level_name(LogLevel level) {
  switch (level) {
    case LogLevel::kErr: return "err";
    case LogLevel::kWarning: return "warning";
    case LogLevel::kNotice: return "notice";
    case LogLevel::kInfo: return "info";
    case LogLevel::kDebug: return "debug";
  }
  return "info";
}

bool parse_config_text(const std::string& text, const std::string& name, DaemonOptions* cfg, std::string* error) {
  ParseState st;
  st.text = &text;
  st.cfg = *cfg;
  const int r = ini_parse_stream(read_line, &st, on_key, &st);
  std::string message;
  if (st.error_line && (r <= 0 || r >= st.error_line)) {
    message = name + ":" + std::to_string(st.error_line) + ": " + st.error;
  } else if (r > 0) {
    message = name + ":" + std::to_string(r) + ": syntax error (not [section], key = value or a comment)";
  } else if (r < 0) {
    message = name + ": out of memory";  // inih's -2: a heap line buffer it could not get
  }
  if (!message.empty()) {
    if (error) *error = message;
    return false;
  }
  *cfg = std::move(st.cfg);
  return true;
}

bool load_config_file(const std::string& path, DaemonOptions* cfg, std::string* error) {
  auto failed = [&](const char* what) {
    if (error) *error = path + ": " + what + " (" + std::strerror(errno) + ")";
    return false;
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return failed("cannot open");
  // A directory opens fine and fails only at read: say so as a failure to open.
  struct stat sb;
  if (::fstat(fd, &sb) == 0 && S_ISDIR(sb.st_mode)) {
    ::close(fd);
    errno = EISDIR;
    return failed("cannot open");
  }
  std::string text;
  char buf[4096];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int saved = errno;
      ::close(fd);
      errno = saved;
      return failed("cannot read");
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  DaemonOptions parsed = *cfg;
  if (!parse_config_text(text, path, &parsed, error)) return false;
  parsed.source_file = path;
  *cfg = std::move(parsed);
  return true;
}

bool apply_override(const std::string& assignment, DaemonOptions* cfg, std::string* error) {
  const std::size_t eq = assignment.find('=');
  const std::string_view option = trim(std::string_view(assignment).substr(0, eq));
  if (eq == std::string::npos) {
    if (error) *error = "--" + std::string(option) + ": expected section.key=value, e.g. pipeline.particles=200";
    return false;
  }
  return set_by_option(option, std::string(trim(std::string_view(assignment).substr(eq + 1))), cfg, error);
}

bool parse_listen(const std::string& text, ListenAddress* out, std::string* error) {
  const std::string t(trim(text));
  auto failed = [&](const std::string& reason) {
    if (error) *error = quoted(t) + ": " + reason;
    return false;
  };
  ListenAddress a;
  a.text = t;
  if (t.empty()) return failed("empty address (unix:PATH or tcp:HOST:PORT)");
  if (starts_with(t, "unix:")) {
    a.kind = ListenAddress::Kind::kUnix;
    a.path = t.substr(5);
    if (a.path.empty()) return failed("unix: needs a socket path");
    if (a.path.find('\0') != std::string::npos) return failed("the path holds a NUL byte");
    if (a.path[0] == '@') return failed("abstract sockets ('@') are not supported: give a file path");
    if (a.path.size() >= kUnixPathMax)
      return failed("the path is " + std::to_string(a.path.size()) + " bytes, a unix socket's can be at most " +
                    std::to_string(kUnixPathMax - 1));
    *out = std::move(a);
    return true;
  }
  if (!starts_with(t, "tcp:")) return failed("not unix:PATH or tcp:HOST:PORT");
  a.kind = ListenAddress::Kind::kTcp;
  const std::string rest = t.substr(4);
  std::string port;
  unsigned char scratch[sizeof(struct in6_addr)];
  if (!rest.empty() && rest[0] == '[') {
    const std::size_t close = rest.find(']');
    if (close == std::string::npos) return failed("no ']' after the IPv6 address");
    a.host = rest.substr(1, close - 1);
    if (rest.compare(close + 1, 1, ":") != 0) return failed("no :PORT after the host (tcp:HOST:PORT)");
    port = rest.substr(close + 2);
    if (inet_pton(AF_INET6, a.host.c_str(), scratch) != 1) return failed("not an IPv6 address: " + quoted(a.host));
  } else {
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string::npos) return failed("no :PORT after the host (tcp:HOST:PORT)");
    a.host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
    if (a.host.empty()) return failed("no host (tcp:HOST:PORT; 0.0.0.0 or [::] for every interface)");
    if (a.host.find(':') != std::string::npos) return failed("an IPv6 address goes in brackets: tcp:[ADDRESS]:PORT");
    if (a.host != "localhost" && inet_pton(AF_INET, a.host.c_str(), scratch) != 1)
      return failed("host " + quoted(a.host) + " is not an IPv4 address or localhost (IPv6: tcp:[ADDRESS]:PORT)");
  }
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port) > 65535)
    return failed("port " + quoted(port) + " is not a number 0..65535");
  a.port = std::stoi(port);
  *out = std::move(a);
  return true;
}

bool parse_source_uri(const std::string& text, SourceUri* out, std::string* error) {
  auto failed = [&](const std::string& reason) {
    if (error) *error = reason;
    return false;
  };
  SourceUri s;
  if (starts_with(text, "v4l2:")) {
    s.kind = SourceUri::Kind::kV4l2;
    s.target = text.substr(5);
    if (s.target.empty() || s.target[0] != '/') return failed("v4l2: needs a device path (v4l2:/dev/videoN)");
  } else if (starts_with(text, "libcamera:")) {
    s.kind = SourceUri::Kind::kLibcamera;
    s.target = text.substr(10);
    if (s.target.empty()) return failed("libcamera: needs a camera id (libcamera:ID)");
  } else if (starts_with(text, "replay:")) {
    s.kind = SourceUri::Kind::kReplay;
    s.target = text.substr(7);
    constexpr std::string_view kFast = "@fast";
    if (s.target.size() >= kFast.size() && s.target.compare(s.target.size() - kFast.size(), kFast.size(), kFast) == 0) {
      s.fast = true;
      s.target.resize(s.target.size() - kFast.size());
    }
    if (s.target.empty()) return failed("replay: needs a frames directory or video (replay:PATH[@fast])");
  } else {
    return failed("not a source: " + quoted(text) + " (v4l2:/dev/videoN, libcamera:ID or replay:PATH[@fast])");
  }
  if (s.target.find('\0') != std::string::npos) return failed("the source holds a NUL byte");
  *out = std::move(s);
  return true;
}

std::string validate_config(const DaemonOptions& cfg) {
  if (cfg.source_uri.empty()) return "no source: set [source] uri in the config file, or pass --source";
  // Every value goes back through its key's parser, so a config built in code meets the
  // same ranges as one read from a file.
  for (const Key& k : kKeys) {
    DaemonOptions scratch = cfg;
    std::string why;
    if (!k.set(k.get(cfg), &scratch, &why)) return std::string("[") + k.section + "] " + k.name + ": " + why;
  }
  if (cfg.model_autosave && cfg.model_save.empty())
    return "[model] autosave: true needs [model] save (where to write the model)";
  SourceUri source;
  parse_source_uri(cfg.source_uri, &source, nullptr);
  if (source.kind == SourceUri::Kind::kReplay && cfg.source_wait_clients > cfg.max_clients)
    return "[source] wait_clients: " + std::to_string(cfg.source_wait_clients) +
           " clients can never connect with [server] max_clients = " + std::to_string(cfg.max_clients);
  return "";
}

std::vector<std::string> keys_needing_restart(const DaemonOptions& old_cfg, const DaemonOptions& new_cfg) {
  std::vector<std::string> keys;
  for (const Key& k : kKeys)
    if (!k.live && k.get(old_cfg) != k.get(new_cfg)) keys.push_back(std::string(k.section) + "." + k.name);
  return keys;
}

std::string format_config(const DaemonOptions& cfg) {
  std::string out;
  const char* section = "";
  for (const Key& k : kKeys) {
    if (std::strcmp(section, k.section) != 0) {
      out += std::string(out.empty() ? "" : "\n") + "[" + k.section + "]\n";
      section = k.section;
    }
    const std::string value = k.get(cfg);
    out += std::string(k.name) + (value.empty() ? " =\n" : " = " + value + "\n");
  }
  return out;
}

}  // namespace mn::daemon
