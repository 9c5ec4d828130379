// SPDX-License-Identifier: Apache-2.0
// marionette-client: a small pose-stream client for marionetted (docs/design.md, "Pose
// stream"). Connects to unix:PATH or tcp:HOST:PORT, optionally sends one command line,
// and prints every line it receives (or writes them to a file) until the daemon closes
// the stream, a count of poses is reached, or a time runs out. What the README's first
// command shows, and what the daemon's end-to-end tests read the stream with.
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

const char* kUsage =
    "usage: marionette-client unix:PATH|tcp:HOST:PORT [--out FILE] [--poses N] [--seconds S]\n"
    "                         [--send JSON] [--quiet]\n"
    "  prints each pose-stream line; --poses N stops after N pose messages, --seconds S after S\n"
    "  seconds; --send sends one command line first, e.g. --send '{\"cmd\":\"recalibrate\"}'\n";

int connect_to(const std::string& address, std::string* why) {
  if (address.rfind("unix:", 0) == 0) {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::string path = address.substr(5);
    if (path.empty() || path.size() >= sizeof a.sun_path) {
      *why = address + ": bad socket path";
      return -1;
    }
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      *why = address + ": " + std::strerror(errno);
      close(fd);
      return -1;
    }
    return fd;
  }
  if (address.rfind("tcp:", 0) == 0) {
    const std::string hp = address.substr(4);
    const std::size_t colon = hp.rfind(':');
    if (colon == std::string::npos) {
      *why = address + ": expected tcp:HOST:PORT";
      return -1;
    }
    std::string host = hp.substr(0, colon);
    if (host.size() > 2 && host.front() == '[') host = host.substr(1, host.size() - 2);
    addrinfo hints{};
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    if (const int e = getaddrinfo(host.c_str(), hp.substr(colon + 1).c_str(), &hints, &res); e != 0) {
      *why = address + ": " + gai_strerror(e);
      return -1;
    }
    const int fd = socket(res->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const bool ok = connect(fd, res->ai_addr, res->ai_addrlen) == 0;
    freeaddrinfo(res);
    if (!ok) {
      *why = address + ": " + std::strerror(errno);
      close(fd);
      return -1;
    }
    return fd;
  }
  *why = address + ": expected unix:PATH or tcp:HOST:PORT";
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string address, out_path, send_line;
  long max_poses = -1;
  double seconds = -1;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "marionette-client: %s needs a value\n%s", a.c_str(), kUsage);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out")
      out_path = value();
    else if (a == "--poses")
      max_poses = std::strtol(value().c_str(), nullptr, 10);
    else if (a == "--seconds")
      seconds = std::strtod(value().c_str(), nullptr);
    else if (a == "--send")
      send_line = value();
    else if (a == "--quiet")
      quiet = true;
    else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (address.empty() && a.rfind("--", 0) != 0)
      address = a;
    else {
      std::fprintf(stderr, "marionette-client: unknown argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (address.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  std::string why;
  const int fd = connect_to(address, &why);
  if (fd < 0) {
    std::fprintf(stderr, "marionette-client: %s\n", why.c_str());
    return 1;
  }
  if (!send_line.empty()) {
    send_line += '\n';
    if (send(fd, send_line.data(), send_line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(send_line.size())) {
      std::fprintf(stderr, "marionette-client: %s: cannot send the command: %s\n", address.c_str(),
                   std::strerror(errno));
      return 1;
    }
  }
  FILE* out = stdout;
  if (!out_path.empty() && !(out = std::fopen(out_path.c_str(), "w"))) {
    std::fprintf(stderr, "marionette-client: %s: cannot write: %s\n", out_path.c_str(), std::strerror(errno));
    return 1;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(seconds * 1000));
  std::string pending;
  long poses = 0, lines = 0;
  bool failed = false;
  char buf[65536];
  for (;;) {
    int timeout = -1;
    if (seconds >= 0) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now()).count();
      if (left <= 0) break;
      timeout = static_cast<int>(left);
    }
    pollfd p{fd, POLLIN, 0};
    const int ready = poll(&p, 1, timeout);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) break;  // --seconds ran out
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      std::fprintf(stderr, "marionette-client: %s: %s\n", address.c_str(), std::strerror(errno));
      failed = true;
      break;
    }
    if (n == 0) break;  // the daemon closed the stream
    pending.append(buf, static_cast<std::size_t>(n));
    std::size_t start = 0, nl;
    bool done = false;
    while ((nl = pending.find('\n', start)) != std::string::npos) {
      const std::string_view line(pending.data() + start, nl + 1 - start);
      start = nl + 1;
      ++lines;
      if (!quiet || out != stdout) std::fwrite(line.data(), 1, line.size(), out);
      if (line.rfind("{\"type\":\"pose\"", 0) == 0 && ++poses == max_poses) {
        done = true;
        break;
      }
    }
    pending.erase(0, start);
    std::fflush(out);  // each batch as it comes: a reader of the file or pipe sees it live
    if (done) break;
  }
  if (out != stdout) std::fclose(out);
  close(fd);
  std::fprintf(stderr, "marionette-client: %ld lines, %ld poses from %s\n", lines, poses, address.c_str());
  if (max_poses > 0 && poses < max_poses) {
    std::fprintf(stderr, "marionette-client: the stream ended before %ld poses\n", max_poses);
    return 1;
  }
  return failed ? 1 : 0;
}
