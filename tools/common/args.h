// SPDX-License-Identifier: Apache-2.0
// A small command-line reader shared by every `marionette` subcommand: positional
// arguments plus `--name value` / `--flag` options, with errors that name the
// argument at fault in one line (docs/design.md, "CLI").
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace mn::tools {

/// Thrown for a bad command line; main() prints "marionette <cmd>: <what>" and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  /// `value_options` take a value (`--out DIR`), `flag_options` do not (`--json`).
  /// Anything else starting with "--" is an error, as is a missing value.
  Args(int argc, char** argv, const std::set<std::string>& value_options, const std::set<std::string>& flag_options);

  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& name) const { return values_.count(name) > 0 || flags_.count(name) > 0; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  /// The value of a required option; UsageError naming it when absent.
  std::string required(const std::string& name) const;
  /// Integer / double options with range checks; UsageError names the option and the bad text.
  std::int64_t integer(const std::string& name, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const;
  double real(const std::string& name, double fallback, double lo, double hi) const;
  /// Exactly `n` positional arguments, named in `what` for the error ("INPUT").
  void expect_positional(std::size_t n, const std::string& what) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

/// Parses "WxH" (e.g. "640x480"); UsageError on anything else or a side outside [16, 8192].
void parse_size(const std::string& text, const std::string& option, int* width, int* height);

/// Checks, before the long work that ends in writing `path`, that the directory it goes
/// in exists: std::runtime_error "PATH: directory DIR does not exist" (exit 1) otherwise,
/// so that a mistyped --out costs nothing instead of the acquisition it would have ended.
void require_output_directory(const std::string& path);

}  // namespace mn::tools
