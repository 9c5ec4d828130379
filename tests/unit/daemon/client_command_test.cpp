// SPDX-License-Identifier: Apache-2.0
// What clients may send marionetted: the two commands exactly, every other line refused
// with its reason (garbage bytes and over-long lines included), and the error message
// sent back always one valid JSON line.
#include "firmware_app/client_command.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>
#include <string>

namespace mn::daemon {
namespace {

std::string Refusal(std::string_view line) {
  std::string error;
  EXPECT_EQ(parse_client_command(line, &error), ClientCommand::kInvalid) << line;
  return error;
}

TEST(ClientCommand, AcceptsTheTwoCommands) {
  std::string error;
  EXPECT_EQ(parse_client_command(R"({"cmd":"recalibrate"})", &error), ClientCommand::kRecalibrate);
  EXPECT_EQ(parse_client_command(R"({"cmd":"save_model"})", &error), ClientCommand::kSaveModel);
  // JSON whitespace, a telnet client's '\r' included.
  EXPECT_EQ(parse_client_command(" { \"cmd\" : \"save_model\" }\r", &error), ClientCommand::kSaveModel);
  EXPECT_EQ(parse_client_command(R"({"cmd":"recalibrate"})", nullptr), ClientCommand::kRecalibrate);
}

TEST(ClientCommand, RefusesEverythingElseWithAReason) {
  EXPECT_EQ(Refusal(""), "empty line");
  EXPECT_EQ(Refusal("recalibrate"), "not valid JSON");
  EXPECT_EQ(Refusal(R"({"cmd":"recalibrate"})"
                    "x"),
            "not valid JSON");
  EXPECT_EQ(Refusal(R"({"cmd":"recalibrate"} {"cmd":"save_model"})"), "not valid JSON");
  EXPECT_EQ(Refusal(R"({"cmd":"recalibrate")"), "not valid JSON");
  EXPECT_EQ(Refusal("\"\\ud800\""), "not valid JSON");  // a lone surrogate
  EXPECT_EQ(Refusal(R"(["cmd","recalibrate"])"), "not an object");
  EXPECT_EQ(Refusal(R"("recalibrate")"), "not an object");
  EXPECT_EQ(Refusal("null"), "not an object");
  EXPECT_EQ(Refusal("{}"), "no \"cmd\" member");
  EXPECT_EQ(Refusal(R"({"cmd":1})"), "\"cmd\" is not a string");
  EXPECT_EQ(Refusal(R"({"cmd":["recalibrate"]})"), "\"cmd\" is not a string");
  EXPECT_EQ(Refusal(R"({"cmd":"recalibrat"})"), "unknown command 'recalibrat' (recalibrate, save_model)");
  EXPECT_EQ(Refusal(R"({"cmd":"RECALIBRATE"})"), "unknown command 'RECALIBRATE' (recalibrate, save_model)");
  EXPECT_EQ(Refusal(R"({"cmd":""})"), "unknown command '' (recalibrate, save_model)");
  EXPECT_EQ(Refusal(R"({"cmd":"recalibrate","force":true})"), "unexpected member 'force'");
  EXPECT_EQ(Refusal(R"({"comd":"recalibrate"})"), "unexpected member 'comd'");
  EXPECT_EQ(Refusal(R"({"cmd":"save_model","cmd":"recalibrate"})"), "member 'cmd' given twice");
  // A member of a nested object is not a top-level member.
  EXPECT_EQ(Refusal(R"({"cmd":{"cmd":"recalibrate"}})"), "\"cmd\" is not a string");
  // The client's text is echoed short.
  EXPECT_EQ(Refusal("{\"cmd\":\"" + std::string(100, 'z') + "\"}"),
            "unknown command '" + std::string(40, 'z') + "...' (recalibrate, save_model)");
}

TEST(ClientCommand, RefusesOverLongLinesWithoutParsingThem) {
  const std::string padded = "{\"cmd\":\"recalibrate\"" + std::string(kMaxClientLineBytes, ' ') + "}";
  EXPECT_EQ(Refusal(padded), "line too long (" + std::to_string(padded.size()) + " bytes, at most 1024)");
  // Exactly at the limit is still parsed.
  std::string at_limit = "{\"cmd\":\"recalibrate\"}";
  at_limit.insert(1, kMaxClientLineBytes - at_limit.size(), ' ');
  ASSERT_EQ(at_limit.size(), kMaxClientLineBytes);
  std::string error;
  EXPECT_EQ(parse_client_command(at_limit, &error), ClientCommand::kRecalibrate) << error;
  // Deep nesting within the limit is only an object that is not one.
  EXPECT_EQ(Refusal(std::string(500, '[') + std::string(500, ']')), "not an object");
}

TEST(ClientCommand, NeverThrowsOnGarbage) {
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    std::string line(static_cast<std::size_t>(rng() % 64), '\0');
    for (char& c : line) c = static_cast<char>(rng());
    std::string error;
    ClientCommand c = ClientCommand::kRecalibrate;
    EXPECT_NO_THROW(c = parse_client_command(line, &error));
    EXPECT_EQ(c, ClientCommand::kInvalid);
    EXPECT_FALSE(error.empty());
  }
  EXPECT_EQ(Refusal(std::string("{\"cmd\":\"re\0calibrate\"}", 23)), "not valid JSON");
  EXPECT_EQ(Refusal("{\"cmd\":\"\xff\xfe\"}"), "not valid JSON");
}

TEST(ClientCommand, ErrorMessagesAreOneValidJsonLine) {
  EXPECT_EQ(error_message("unknown command 'x'"), "{\"type\":\"error\",\"error\":\"unknown command 'x'\"}\n");
  EXPECT_EQ(error_message("a \"quote\"\n\\"), "{\"type\":\"error\",\"error\":\"a \\\"quote\\\"\\n\\\\\"}\n");

  // At most 200 bytes of the reason, cut between characters.
  const std::string euros = [] {
    std::string s;
    for (int i = 0; i < 100; ++i) s += "\xE2\x82\xAC";  // 3 bytes each
    return s;
  }();
  const nlohmann::json long_one = nlohmann::json::parse(error_message(euros));
  EXPECT_EQ(long_one["error"].get<std::string>(), euros.substr(0, 198));

  // Bytes that are not UTF-8 are replaced, never passed on or thrown over.
  const std::string msg = error_message("bad \xff\xc3 bytes");
  ASSERT_EQ(msg.back(), '\n');
  EXPECT_EQ(msg.find('\n'), msg.size() - 1);
  const nlohmann::json j = nlohmann::json::parse(msg);
  EXPECT_EQ(j["type"], "error");
  EXPECT_EQ(j["error"].get<std::string>(), "bad \xEF\xBF\xBD\xEF\xBF\xBD bytes");
}

}  // namespace
}  // namespace mn::daemon
