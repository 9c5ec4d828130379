// SPDX-License-Identifier: Apache-2.0
// The pose server (see pose_server.h). Locking: `mu_` guards the client list, every
// client's send queue and the command queue. Only the server thread changes the client
// list, so it reads the list without the lock; the frame loop's broadcast() only takes
// `mu_` to copy bytes, never anything else.
#include "pose_server.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "log.h"

namespace mn::daemon {

namespace {
constexpr std::size_t kMaxCommandLine = kMaxClientLineBytes;
constexpr std::size_t kMaxPendingCommands = 16;  // beyond: "busy", not an unbounded queue
constexpr int kAcceptPauseMs = 200;              // after accept4 fails (no fds left): let poll rest
constexpr int kReadsPerRound = 16;               // of a client's input buffer (kMaxCommandLine) each
constexpr int kBacklog = 64;                     // listen(2)'s queue of connections not yet accepted
constexpr std::string_view kTooMany = "{\"type\":\"error\",\"error\":\"too many clients\"}\n";

bool starts_with(const char* line, std::size_t n, std::string_view prefix) {
  return n >= prefix.size() && std::memcmp(line, prefix.data(), prefix.size()) == 0;
}

std::string errno_text() { return std::strerror(errno); }

// A listening unix socket at a.path, mode `mode`, or -1 with *why. A socket file already
// there is replaced when it is stale (from a crash), never when a server answers on it.
int listen_unix(const ListenAddress& a, unsigned mode, std::string* why) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (a.path.size() >= sizeof(addr.sun_path)) {
    *why = a.text + ": the socket path is too long";
    return -1;
  }
  std::memcpy(addr.sun_path, a.path.c_str(), a.path.size() + 1);
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  struct stat st {};
  if (lstat(a.path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      *why = a.text + ": exists and is not a socket; not replacing it";
      close(fd);
      return -1;
    }
    // A socket file: live if another server answers on it, else stale from a crash.
    const int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const bool live = connect(probe, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    close(probe);
    if (live) {
      *why = a.text + ": another server is listening there";
      close(fd);
      return -1;
    }
    unlink(a.path.c_str());
  }
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      chmod(a.path.c_str(), static_cast<mode_t>(mode)) != 0 || listen(fd, kBacklog) != 0) {
    *why = a.text + ": " + errno_text();
    close(fd);
    return -1;
  }
  return fd;
}

// The address a TCP socket is bound to ("tcp:HOST:PORT", "tcp:[HOST]:PORT"; port 0
// resolved), or `asked` for another address family.
std::string bound_address(int fd, const std::string& asked) {
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  char name[INET6_ADDRSTRLEN] = "?";
  if (bound.ss_family == AF_INET) {
    const auto* in4 = reinterpret_cast<const sockaddr_in*>(&bound);
    inet_ntop(AF_INET, &in4->sin_addr, name, sizeof name);
    return std::string("tcp:") + name + ":" + std::to_string(ntohs(in4->sin_port));
  }
  if (bound.ss_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(&bound);
    inet_ntop(AF_INET6, &in6->sin6_addr, name, sizeof name);
    return std::string("tcp:[") + name + "]:" + std::to_string(ntohs(in6->sin6_port));
  }
  return asked;
}

// A listening TCP socket for a.host:a.port, with *text set to the address bound, or -1
// with *why.
int listen_tcp(const ListenAddress& a, std::string* text, std::string* why) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* res = nullptr;
  const std::string host = a.host == "localhost" ? "127.0.0.1" : a.host;
  const std::string port = std::to_string(a.port);
  if (const int e = getaddrinfo(host.c_str(), port.c_str(), &hints, &res); e != 0) {
    *why = a.text + ": " + gai_strerror(e);
    return -1;
  }
  const int fd = socket(res->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const bool ok = fd >= 0 && bind(fd, res->ai_addr, res->ai_addrlen) == 0 && listen(fd, kBacklog) == 0;
  freeaddrinfo(res);
  if (!ok) {
    *why = a.text + ": " + errno_text();
    if (fd >= 0) close(fd);
    return -1;
  }
  *text = bound_address(fd, *text);
  return fd;
}
}  // namespace

struct PoseServer::Client {
  int fd = -1;
  bool is_unix = false, may_command = false;
  std::uint64_t id = 0;
  bool read_closed = false;       // the peer shut its side: it can still read
  std::atomic<bool> dead{false};  // a send or read failed: close it (drain() reads it too)
  std::string peer;
  std::unique_ptr<char[]> storage;  // the send queue's bytes
  MessageRing queue;
  std::unique_ptr<char[]> inflight;  // the message being sent, once it left the queue
  std::size_t inflight_off = 0, inflight_len = 0;
  char in[kMaxCommandLine];
  std::size_t in_len = 0;
  bool discarding = false;  // inside an over-long line: skip to its end

  bool pending() const { return inflight_off < inflight_len || !queue.empty(); }
};

PoseServer::PoseServer() {
  // Reserved once so that keeping the greeting lines does not allocate frame after frame.
  hello_.reserve(256);
  state_.reserve(1024);
  model_.reserve(64 * 1024);
}

PoseServer::~PoseServer() { stop(); }

bool PoseServer::start(const ServerOptions& options, std::string* why) {
  options_ = options;
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) {
    *why = "eventfd: " + errno_text();
    return false;
  }
  for (const ListenAddress& a : options.listen) {
    Listener l;
    l.text = a.text;
    if (a.kind == ListenAddress::Kind::kUnix) {
      l.is_unix = true;
      l.path = a.path;
      l.fd = listen_unix(a, options.socket_mode, why);
    } else {
      l.fd = listen_tcp(a, &l.text, why);
    }
    if (l.fd < 0) return false;
    listeners_.push_back(l);
  }
  thread_ = std::thread([this] { loop(); });
  return true;
}

void PoseServer::stop() {
  quit_ = true;
  if (thread_.joinable()) {
    wake();
    thread_.join();
  }
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& c : clients_) close(c->fd);
  clients_.clear();
  for (const Listener& l : listeners_) {
    close(l.fd);
    if (l.is_unix) unlink(l.path.c_str());
  }
  listeners_.clear();
  if (wake_fd_ >= 0) close(wake_fd_);
  wake_fd_ = -1;
}

void PoseServer::wake() {
  const std::uint64_t one = 1;
  const ssize_t ignored = write(wake_fd_, &one, sizeof one);  // EAGAIN: already awake
  (void)ignored;
}

void PoseServer::broadcast(const char* line, std::size_t n) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (starts_with(line, n, "{\"type\":\"hello\""))
      hello_.assign(line, n);
    else if (starts_with(line, n, "{\"type\":\"model\""))
      model_.assign(line, n);
    else if (starts_with(line, n, "{\"type\":\"state\""))
      state_.assign(line, n);
    for (auto& c : clients_) c->queue.push(line, n);
  }
  wake();
}

void PoseServer::queue_to(Client* c, const std::string& line) {
  std::lock_guard<std::mutex> lock(mu_);
  c->queue.push(line.data(), line.size());
}

void PoseServer::set_limits(int max_clients, std::size_t queue_bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  options_.max_clients = max_clients;
  options_.queue_bytes = queue_bytes;
}

ServerStats PoseServer::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  ServerStats s = stats_;
  s.clients = static_cast<int>(clients_.size());
  s.dropped_messages = closed_dropped_;
  for (const auto& c : clients_) s.dropped_messages += c->queue.dropped();
  return s;
}

std::vector<std::string> PoseServer::endpoints() const {
  std::vector<std::string> out;
  for (const Listener& l : listeners_) out.push_back(l.text);
  return out;
}

void PoseServer::drain(int timeout_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < until) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      bool any = false;
      for (const auto& c : clients_) any = any || (c->pending() && !c->dead);
      if (!any) return;
    }
    wake();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

bool PoseServer::next_command(PendingCommand* out) {
  std::lock_guard<std::mutex> lock(mu_);
  if (commands_.empty()) return false;
  *out = commands_.front();
  commands_.pop_front();
  return true;
}

void PoseServer::reply(std::uint64_t client, const std::string& line) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& c : clients_)
      if (c->id == client) c->queue.push(line.data(), line.size());
  }
  wake();
}

void PoseServer::accept_from(Listener& l) {
  for (;;) {
    const int fd = accept4(l.fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && errno != ECONNABORTED) {
        // Out of fds (EMFILE, ENFILE) or memory: the listener stays readable, so poll
        // would spin. Rest it a while and say so once.
        if (!l.resting) log(LogLevel::kWarning, "%s: cannot accept a client: %s", l.text.c_str(), errno_text().c_str());
        l.resting = true;
        l.rest_until = std::chrono::steady_clock::now() + std::chrono::milliseconds(kAcceptPauseMs);
      }
      return;
    }
    l.resting = false;
    std::size_t queue_bytes;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (static_cast<int>(clients_.size()) >= options_.max_clients) {
        ++stats_.refused;
        const ssize_t ignored = send(fd, kTooMany.data(), kTooMany.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
        (void)ignored;
        close(fd);
        log(LogLevel::kWarning, "%s: refused a client: already %d (server.max_clients)", l.text.c_str(),
            options_.max_clients);
        continue;
      }
      queue_bytes = options_.queue_bytes;
    }
    std::unique_ptr<Client> c;
    try {
      c = std::make_unique<Client>();
      // Zeroed, so every page is resident from the start: a client's memory is paid for
      // when it connects, and RSS stays flat while its queue wraps (the soak checks).
      c->storage.reset(new char[queue_bytes]());
      c->inflight.reset(new char[queue_bytes]());
    } catch (const std::bad_alloc&) {
      log(LogLevel::kWarning, "%s: no memory for another client's queue", l.text.c_str());
      close(fd);
      continue;
    }
    c->fd = fd;
    c->is_unix = l.is_unix;
    c->peer = l.text;
    if (l.is_unix) {
      ucred cred{};
      socklen_t len = sizeof cred;
      if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0) {
        c->may_command = cred.uid == geteuid() || cred.gid == getegid() || cred.uid == 0;
        c->peer += " (pid " + std::to_string(cred.pid) + ", uid " + std::to_string(cred.uid) + ")";
      }
    }
    c->queue.attach(c->storage.get(), queue_bytes);
    std::lock_guard<std::mutex> lock(mu_);
    c->id = next_client_id_++;
    for (const std::string* g : {&hello_, &model_, &state_})
      if (!g->empty()) c->queue.push(g->data(), g->size());
    ++stats_.accepted;
    log(LogLevel::kInfo, "client connected on %s", c->peer.c_str());
    clients_.push_back(std::move(c));
  }
}

void PoseServer::read_from(Client* c) {
  // A bounded share a poll round (poll reports the rest at once): a client that sends
  // without pause must not keep this thread from sending everyone else's poses.
  for (int reads = 0; reads < kReadsPerRound; ++reads) {
    const ssize_t n = recv(c->fd, c->in + c->in_len, sizeof c->in - c->in_len, MSG_DONTWAIT);
    if (n == 0) {
      c->read_closed = true;  // it may still be reading poses
      return;
    }
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c->dead = true;
      return;
    }
    c->in_len += static_cast<std::size_t>(n);
    std::size_t start = 0;
    for (std::size_t i = 0; i < c->in_len; ++i) {
      if (c->in[i] != '\n') continue;
      std::string_view line(c->in + start, i - start);
      start = i + 1;
      if (c->discarding) {
        c->discarding = false;  // the end of an over-long line
        continue;
      }
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.empty()) continue;
      std::string error;
      ClientCommand cmd = ClientCommand::kInvalid;
      if (!c->is_unix)
        error = "commands are taken only on the Unix socket";
      else if (!c->may_command)
        error = "not permitted: commands need the daemon's user or group";
      else
        cmd = parse_client_command(line, &error);
      std::lock_guard<std::mutex> lock(mu_);
      if (cmd != ClientCommand::kInvalid && commands_.size() >= kMaxPendingCommands) {
        cmd = ClientCommand::kInvalid;
        error = "busy: too many commands waiting; try again";
      }
      if (cmd == ClientCommand::kInvalid) {
        ++stats_.bad_lines;
        const std::string reply = error_message(error);
        c->queue.push(reply.data(), reply.size());
      } else {
        ++stats_.commands;
        commands_.push_back({c->id, cmd});  // the frame loop runs it and replies
      }
    }
    std::memmove(c->in, c->in + start, c->in_len - start);
    c->in_len -= start;
    if (c->in_len == sizeof c->in) {
      // No newline in a whole buffer: not a command. Say so once and skip to its end.
      if (!c->discarding) queue_to(c, error_message("line too long (a command is one short line)"));
      c->discarding = true;
      c->in_len = 0;
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.bad_lines;
    }
  }
}

void PoseServer::flush(Client* c) {
  while (!c->dead) {
    if (c->inflight_off < c->inflight_len) {
      const ssize_t n = send(c->fd, c->inflight.get() + c->inflight_off, c->inflight_len - c->inflight_off,
                             MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c->dead = true;
        return;
      }
      c->inflight_off += static_cast<std::size_t>(n);
      if (c->inflight_off < c->inflight_len) return;  // the socket is full: POLLOUT says when
    }
    if (c->queue.empty()) return;
    c->inflight_len = c->queue.front_length();
    c->inflight_off = 0;
    c->queue.pop(c->inflight.get());
  }
}

void PoseServer::close_client(std::size_t i) {
  std::lock_guard<std::mutex> lock(mu_);
  Client& c = *clients_[i];
  closed_dropped_ += c.queue.dropped();
  log(LogLevel::kInfo, "client on %s gone (%ld messages dropped while it was slow)", c.peer.c_str(), c.queue.dropped());
  close(c.fd);
  clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(i));
}

void PoseServer::loop() {
  std::vector<pollfd> fds;
  std::vector<Client*> polled;  // which client each pollfd after the listeners is
  while (!quit_) {
    fds.clear();
    polled.clear();
    fds.push_back({wake_fd_, POLLIN, 0});
    const auto now = std::chrono::steady_clock::now();
    for (Listener& l : listeners_) {
      if (l.resting && now >= l.rest_until) l.resting = false;
      fds.push_back({l.fd, static_cast<short>(l.resting ? 0 : POLLIN), 0});
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& c : clients_) {
        short events = c->read_closed ? 0 : POLLIN;
        if (c->pending()) events |= POLLOUT;
        fds.push_back({c->fd, events, 0});
        polled.push_back(c.get());
      }
    }
    if (poll(fds.data(), fds.size(), 100) < 0 && errno != EINTR) {
      log(LogLevel::kErr, "pose server: poll: %s", errno_text().c_str());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    if (fds[0].revents & POLLIN) {
      std::uint64_t v;
      const ssize_t ignored = read(wake_fd_, &v, sizeof v);
      (void)ignored;
    }
    for (std::size_t i = 0; i < listeners_.size(); ++i)
      if (fds[1 + i].revents & POLLIN) accept_from(listeners_[i]);
    for (std::size_t k = 0; k < polled.size(); ++k) {
      const short re = fds[1 + listeners_.size() + k].revents;
      if (re & POLLIN) read_from(polled[k]);
      if (re & (POLLERR | POLLNVAL)) polled[k]->dead = true;
      if ((re & POLLHUP) && !(re & POLLIN)) polled[k]->dead = true;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& c : clients_) flush(c.get());
    }
    for (std::size_t i = clients_.size(); i-- > 0;)
      if (clients_[i]->dead) close_client(i);
  }
}

}  // namespace mn::daemon
