// SPDX-License-Identifier: Apache-2.0
// What a pose-stream client may send marionetted: one JSON object per line, exactly
// {"cmd":"recalibrate"} or {"cmd":"save_model"}. Anything else (another member, a typo,
// bytes that are not JSON) is refused with a reason, which the daemon sends back as an
// error message, so a mistake is loud instead of silently ignored.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace mn::daemon {

enum class ClientCommand { kRecalibrate, kSaveModel, kInvalid };

/// The longest command line worth parsing, newline excluded. A valid command is about 25
/// bytes; the daemon's line reader should drop (and answer) a longer line without
/// buffering more of it than this.
constexpr std::size_t kMaxClientLineBytes = 1024;

/// `line` is one line without its '\n' (a trailing '\r' is JSON whitespace, so telnet-
/// style line ends work). Returns kInvalid with a short reason in *error, the first that
/// applies of: "empty line", "line too long (N bytes, at most 1024)", "not valid JSON",
/// "not an object", "member 'y' given twice", "unexpected member 'y'", "no \"cmd\"
/// member", "\"cmd\" is not a string", "unknown command 'x' (recalibrate, save_model)"
/// (client text in a reason is cut to 40 bytes). Never throws, whatever the bytes.
ClientCommand parse_client_command(std::string_view line, std::string* error);

/// The message that answers a refused line: {"type":"error","error":"REASON"} and '\n',
/// REASON JSON-escaped and cut to its first 200 bytes (at a UTF-8 character boundary;
/// bytes that are not UTF-8 become U+FFFD), so the line is valid JSON whatever the reason.
std::string error_message(std::string_view reason);

}  // namespace mn::daemon
