// Reply lines: the names of docs/protocol.md, one line each, the client's id echoed.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "bytewrist/ipc/reply.hpp"

namespace bytewrist::ipc {
namespace {

using json = nlohmann::json;

TEST(ReplyLine, EchoesTheClientIdWithItsType) {
  const json object = json::parse(reply_line(Reply{}, "\"abc\""));
  EXPECT_EQ(object["ok"], true);
  EXPECT_EQ(object["id"], "abc");
}

TEST(ReplyLine, SaysWhetherTheSetpointWasClampedAndWhatIsApplied) {
  Reply reply;
  reply.clamped = true;
  reply.rpy = std::array<double, 3>{0.68, 0.0, 0.0};
  const std::string line = reply_line(reply, "");
  ASSERT_EQ(line.back(), '\n');
  const json object = json::parse(line);
  EXPECT_EQ(object["clamped"], true);
  EXPECT_EQ(object["rpy"], json({0.68, 0.0, 0.0}));
}

TEST(ReplyLine, CarriesTheRefusalReason) {
  const json object = json::parse(reply_line(Reply::refused("a fault is latched"), ""));
  EXPECT_EQ(object["ok"], false);
  EXPECT_EQ(object["error"], "a fault is latched");
}

TEST(ErrorLine, NamesTheKindOfBadRequest) {
  const json object = json::parse(
      error_line(RequestError{RequestErrorKind::unknown_command, "unknown cmd \"x\"", "3"}));
  EXPECT_EQ(object["ok"], false);
  EXPECT_EQ(object["code"], "unknown_command");
  EXPECT_EQ(object["id"], 3);
}

TEST(StatusLine, IsTheStatusObjectMarkedOk) {
  const json object = json::parse(status_line(json{{"state", "ready"}}, ""));
  EXPECT_EQ(object["ok"], true);
  EXPECT_EQ(object["state"], "ready");
}

}  // namespace
}  // namespace bytewrist::ipc
