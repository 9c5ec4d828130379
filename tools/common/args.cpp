// SPDX-License-Identifier: Apache-2.0
// Command-line reading for the marionette subcommands (see args.h).
#include "common/args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace mn::tools {

Args::Args(int argc, char** argv, const std::set<std::string>& value_options,
           const std::set<std::string>& flag_options) {
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      const std::string name = a.substr(2);
      if (value_options.count(name)) {
        if (i + 1 >= argc) throw UsageError("option --" + name + " needs a value");
        values_[name] = argv[++i];
      } else if (flag_options.count(name)) {
        flags_.insert(name);
      } else {
        throw UsageError("unknown option --" + name);
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::required(const std::string& name) const {
  auto v = value(name);
  if (!v) throw UsageError("missing required option --" + name);
  return *v;
}

std::int64_t Args::integer(const std::string& name, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const {
  auto v = value(name);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  const long long x = std::strtoll(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || errno != 0) throw UsageError("--" + name + " wants an integer, got '" + *v + "'");
  if (x < lo || x > hi)
    throw UsageError("--" + name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + *v);
  return x;
}

double Args::real(const std::string& name, double fallback, double lo, double hi) const {
  auto v = value(name);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0' || errno != 0 || !std::isfinite(x))
    throw UsageError("--" + name + " wants a number, got '" + *v + "'");
  if (x < lo || x > hi)
    throw UsageError("--" + name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + *v);
  return x;
}

void Args::expect_positional(std::size_t n, const std::string& what) const {
  if (positional_.size() < n) throw UsageError("missing " + what);
  if (positional_.size() > n) throw UsageError("unexpected argument '" + positional_[n] + "'");
}

void parse_size(const std::string& text, const std::string& option, int* width, int* height) {
  // strtol must read from strings that outlive it, so split into named copies first.
  const auto x = text.find('x');
  const std::string w_text = x == std::string::npos ? "" : text.substr(0, x);
  const std::string h_text = x == std::string::npos ? "" : text.substr(x + 1);
  char* w_end = nullptr;
  char* h_end = nullptr;
  const long w = std::strtol(w_text.c_str(), &w_end, 10);
  const long h = std::strtol(h_text.c_str(), &h_end, 10);
  if (w_text.empty() || h_text.empty() || *w_end != '\0' || *h_end != '\0')
    throw UsageError("--" + option + " wants WIDTHxHEIGHT (e.g. 640x480), got '" + text + "'");
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    throw UsageError("--" + option + " sides must be in [16, 8192], got '" + text + "'");
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
}

void require_output_directory(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
    throw std::runtime_error(path + ": directory " + dir.string() + " does not exist");
}

}  // namespace mn::tools
