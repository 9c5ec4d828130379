// SPDX-License-Identifier: Apache-2.0
// Runs the built `marionetted` (or any built program) as a real child process for the
// daemon's tests: its stderr (the log) goes to a file the test can wait on, it can be
// signalled, and it is killed if a test ends without stopping it.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace mn::testing {

class ChildProcess {
 public:
  /// Starts build/bin/PROGRAM with `args`, stdout to `stdout_path` ("" = /dev/null),
  /// stderr to `log_path`.
  /// `env`: extra KEY=VALUE variables for the child.
  ChildProcess(const std::string& program, const std::vector<std::string>& args, const std::string& log_path,
               const std::string& stdout_path = "", const std::vector<std::string>& env = {});
  ~ChildProcess();  // SIGKILLs a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// The log so far.
  std::string log() const;
  /// Waits until the log contains `text`; false after `timeout_s` or if the child exits first.
  bool wait_for_log(const std::string& text, double timeout_s) const;
  /// The first "listening on tcp:HOST:PORT" address in the log ("" if none yet).
  std::string tcp_address() const;
  void signal(int sig) const;
  /// Waits for the child to exit: its exit status, 128 + signal when killed, -1 on timeout.
  int wait(double timeout_s);
  bool running();

 private:
  pid_t pid_ = -1;
  std::string log_path_;
  int status_ = -1;
};

}  // namespace mn::testing
