// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the lines pose-stream clients send (firmware_app/client_command.h). Any
// bytes give a command or a reason, never an exception; a command is exactly one of the
// two objects; the error message answering a line, and one quoting the raw bytes
// themselves, is always a single valid JSON line.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "firmware_app/client_command.h"
#include "fuzz_check.h"

namespace {

void check_error_line(const std::string& message) {
  FUZZ_CHECK(!message.empty() && message.back() == '\n', "no newline at the end");
  FUZZ_CHECK(message.find('\n') == message.size() - 1, "more than one line");
  const nlohmann::json j = nlohmann::json::parse(message, nullptr, /*allow_exceptions=*/false);
  FUZZ_CHECK(j.is_object() && j.size() == 2, message.c_str());
  FUZZ_CHECK(j.value("type", "") == "error", message.c_str());
  FUZZ_CHECK(j["error"].is_string() && j["error"].get<std::string>().size() <= 3 * 200, message.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mn::daemon;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  std::string error;
  const ClientCommand command = parse_client_command(line, &error);
  if (command == ClientCommand::kInvalid) {
    FUZZ_CHECK(!error.empty(), "refused without a reason");
    check_error_line(error_message(error));
  } else {
    FUZZ_CHECK(size <= kMaxClientLineBytes, "an over-long line accepted");
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    const char* name = command == ClientCommand::kRecalibrate ? "recalibrate" : "save_model";
    FUZZ_CHECK(j == nlohmann::json({{"cmd", name}}), "a command that is not exactly {\"cmd\":...}");
  }
  check_error_line(error_message(line));
  return 0;
}
