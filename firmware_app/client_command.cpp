// SPDX-License-Identifier: Apache-2.0
// Client commands (see client_command.h). nlohmann::json parses without exceptions; a
// parser callback sees every top-level key, so a member given twice (which the DOM would
// collapse into one) is refused too.
#include "firmware_app/client_command.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

namespace mn::daemon {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxReasonBytes = 200;
constexpr std::size_t kMaxEchoBytes = 40;

// Cuts `s` to at most `max` bytes without splitting a UTF-8 sequence.
std::string_view cut_utf8(std::string_view s, std::size_t max) {
  if (s.size() <= max) return s;
  std::size_t n = max;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n);
}

// A client's text echoed in a reason: short, and marked when cut.
std::string echo(const std::string& s) {
  const std::string_view cut = cut_utf8(s, kMaxEchoBytes);
  return "'" + std::string(cut) + (cut.size() < s.size() ? "...'" : "'");
}

}  // namespace

ClientCommand parse_client_command(std::string_view line, std::string* error) {
  auto invalid = [&](std::string reason) {
    if (error) *error = std::move(reason);
    return ClientCommand::kInvalid;
  };
  if (line.empty()) return invalid("empty line");
  if (line.size() > kMaxClientLineBytes)
    return invalid("line too long (" + std::to_string(line.size()) + " bytes, at most " +
                   std::to_string(kMaxClientLineBytes) + ")");
  std::string repeated;
  std::vector<std::string> seen;
  const json::parser_callback_t on_event = [&](int depth, json::parse_event_t event, json& parsed) {
    // Depth 1 is the top-level object's own members.
    if (event == json::parse_event_t::key && depth == 1 && parsed.is_string() && repeated.empty()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) repeated = key;
      seen.push_back(key);
    }
    return true;
  };
  json j;
  try {
    j = json::parse(line.begin(), line.end(), on_event, /*allow_exceptions=*/false);
  } catch (...) {
    // Documented not to throw with allow_exceptions = false; kept so that no future
    // version can turn a client's bytes into a crash of the daemon.
    return invalid("not valid JSON");
  }
  if (j.is_discarded()) return invalid("not valid JSON");
  if (!j.is_object()) return invalid("not an object");
  if (!repeated.empty()) return invalid("member " + echo(repeated) + " given twice");
  for (const auto& member : j.items())
    if (member.key() != "cmd") return invalid("unexpected member " + echo(member.key()));
  const auto cmd = j.find("cmd");
  if (cmd == j.end()) return invalid("no \"cmd\" member");
  if (!cmd->is_string()) return invalid("\"cmd\" is not a string");
  const std::string& name = cmd->get_ref<const std::string&>();
  if (name == "recalibrate") return ClientCommand::kRecalibrate;
  if (name == "save_model") return ClientCommand::kSaveModel;
  return invalid("unknown command " + echo(name) + " (recalibrate, save_model)");
}

std::string error_message(std::string_view reason) {
  nlohmann::ordered_json j;
  j["type"] = "error";
  j["error"] = std::string(cut_utf8(reason, kMaxReasonBytes));
  return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace mn::daemon
