// SPDX-License-Identifier: Apache-2.0
// Fuzz target: marionetted's config parsers (firmware_app/config.h). The bytes are read
// as a config file, as one command-line override and as one listen address. A file that
// parses validates (either way) without crashing and formats to text that parses back
// to the same config; a refusal names the file and a line.
#include <cstddef>
#include <cstdint>
#include <string>

#include "firmware_app/config.h"
#include "fuzz_check.h"

namespace {

// inih's line buffer: formatting can lengthen a line ("a=b" -> "a = b"), and a config
// whose formatted lines no longer fit cannot be read back; that is not a parser bug.
bool lines_fit(const std::string& text) {
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end - start > 199) return false;
    start = end + 1;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mn::daemon;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string error;

  DaemonOptions cfg;
  if (parse_config_text(text, "fuzz.conf", &cfg, &error)) {
    (void)validate_config(cfg);
    (void)keys_needing_restart(DaemonOptions{}, cfg);
    const std::string formatted = format_config(cfg);
    if (lines_fit(formatted)) {
      DaemonOptions back;
      FUZZ_CHECK(parse_config_text(formatted, "formatted", &back, &error), error.c_str());
      FUZZ_CHECK(format_config(back) == formatted, "formatting changed the config");
      FUZZ_CHECK(keys_needing_restart(cfg, back).empty(), "formatting changed a key");
    }
  } else {
    FUZZ_CHECK(error.rfind("fuzz.conf:", 0) == 0, error.c_str());
  }

  DaemonOptions overridden;
  if (apply_override(text, &overridden, &error)) {
    (void)validate_config(overridden);
  } else {
    FUZZ_CHECK(error.rfind("--", 0) == 0, error.c_str());
  }

  ListenAddress address;
  if (parse_listen(text, &address, &error)) {
    ListenAddress again;
    FUZZ_CHECK(parse_listen(address.text, &again, &error), error.c_str());
    FUZZ_CHECK(again.kind == address.kind && again.path == address.path && again.host == address.host &&
                   again.port == address.port && again.text == address.text,
               "a listen address reads back differently");
  }
  return 0;
}
