// SPDX-License-Identifier: Apache-2.0
// The pose server: the pose stream (docs/design.md, "Pose stream") to every client of
// a Unix socket (mode 0660 by default) and of TCP (127.0.0.1 by default), one JSON
// object per line.
//
// - A new client gets `hello`, the current `model` and the current `state` first.
// - Each client has a bounded queue: a client that reads slowly loses its oldest
//   messages (it sees the gap in `seq`; the server counts them), and never delays the
//   frame loop or the other clients: broadcast() only copies bytes into queues, and one
//   thread of the server's own writes to the sockets without ever blocking.
// - Beyond max_clients a client is told so and closed.
// - Commands (client_command.h) are taken only on the Unix socket and only from a peer
//   of the daemon's own user or group (SO_PEERCRED); anything else, and anything
//   malformed or over-long, gets an `error` line and the daemon carries on. Commands
//   are not run here: they wait in a short queue for the frame loop (next_command()),
//   which runs them between frames and answers with reply(), so a save's fsyncs or a
//   tracker that is busy never keep this thread from sending poses.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "client_command.h"
#include "config.h"
#include "core/message_ring.h"

namespace mn::daemon {

struct ServerOptions {
  std::vector<ListenAddress> listen;
  int max_clients = 16;
  std::size_t queue_bytes = 256 * 1024;  // per client
  unsigned socket_mode = 0660;
};

struct ServerStats {
  int clients = 0;
  long accepted = 0, refused = 0;  // refused: over max_clients
  long dropped_messages = 0;       // lost by slow clients, all clients together
  long commands = 0, bad_lines = 0;
};

/// A command waiting for the frame loop, with the client to answer.
struct PendingCommand {
  std::uint64_t client = 0;
  ClientCommand command = ClientCommand::kInvalid;
};

class PoseServer {
 public:
  PoseServer();
  ~PoseServer();
  PoseServer(const PoseServer&) = delete;
  PoseServer& operator=(const PoseServer&) = delete;

  /// Binds every address (a stale Unix socket file is replaced), then serves on a thread
  /// of its own. False with the reason naming the address when one cannot be bound.
  bool start(const ServerOptions& options, std::string* why);
  /// Stops serving: closes every socket, removes the Unix socket files. Idempotent.
  void stop();

  /// Queues one message line (with its '\n') for every client. Called from the frame
  /// loop: copies bytes and wakes the server, never blocks on a socket, never allocates
  /// (hello, model and state lines are also kept, for clients still to come).
  void broadcast(const char* line, std::size_t length);
  /// The oldest command waiting, if any (for the frame loop).
  bool next_command(PendingCommand* out);
  /// Queues `line` for that client only; nothing when it has gone meanwhile.
  void reply(std::uint64_t client, const std::string& line);
  /// Waits up to `timeout_ms` for every client's queue to be sent (at shutdown).
  void drain(int timeout_ms);

  /// Limits applied on SIGHUP: max_clients now, the queue size for new clients.
  void set_limits(int max_clients, std::size_t queue_bytes);
  ServerStats stats() const;
  /// The addresses really bound ("unix:/run/x.sock", "tcp:127.0.0.1:41234": port 0 resolved).
  std::vector<std::string> endpoints() const;

 private:
  struct Client;
  struct Listener {
    int fd = -1;
    bool is_unix = false;
    bool resting = false;  // accept4 failed for want of fds: not polled until rest_until
    std::chrono::steady_clock::time_point rest_until;
    std::string path;  // unix socket file, removed at stop
    std::string text;
  };
  void loop();
  void accept_from(Listener& l);
  void read_from(Client* c);
  void flush(Client* c);
  void close_client(std::size_t index);
  void queue_to(Client* c, const std::string& line);
  void wake();

  ServerOptions options_;
  std::deque<PendingCommand> commands_;  // bounded: kMaxPendingCommands
  std::uint64_t next_client_id_ = 1;
  std::vector<Listener> listeners_;
  std::vector<std::unique_ptr<Client>> clients_;
  std::string hello_, model_, state_;  // the greeting for a new client
  mutable std::mutex mu_;
  ServerStats stats_;
  long closed_dropped_ = 0;  // messages dropped by clients already gone
  int wake_fd_ = -1;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

}  // namespace mn::daemon
