// SPDX-License-Identifier: Apache-2.0
// Runs the built `marionette` binary with arguments and captures what it printed.
#pragma once

#include <string>
#include <vector>

namespace mn::testing {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs build/bin/marionette with `args` (no shell: arguments are passed as they are).
RunResult run_marionette(const std::vector<std::string>& args);

/// A fresh empty directory under the system temp dir, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& text);

}  // namespace mn::testing
