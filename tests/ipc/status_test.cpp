// The status object and reply lines: the names of docs/protocol.md, null for the unknown, never a
// NaN.
#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "bytewrist/ipc/reply.hpp"
#include "bytewrist/ipc/status.hpp"

namespace bytewrist::ipc {
namespace {

using json = nlohmann::json;

TEST(StatusSnapshot, IsTriviallyCopyableSoTheLoopCanPublishItWithoutLocks) {
  EXPECT_TRUE(std::is_trivially_copyable_v<StatusSnapshot>);
}

TEST(StatusJson, HasEveryFieldOfTheSpecByName) {
  StatusSnapshot status;
  status.state = "enabled";
  status.rpy_cmd = {0.1, 0.2, 0.3};
  status.motors[1].id = 2;
  status.motors[1].mode = "run";
  status.motors[1].faults[0] = "over_temperature";
  status.motors[1].fault_count = 1;
  status.motors[1].age_ms = 1.5;
  status.loop.overruns = 4;
  const json object = to_json(status);
  for (const char* key :
       {"state", "rpy_cmd", "rpy_meas", "theta_meas", "motors", "fault", "loop"}) {
    EXPECT_TRUE(object.contains(key)) << key;
  }
  EXPECT_EQ(object["state"], "enabled");
  EXPECT_EQ(object["rpy_cmd"], json({0.1, 0.2, 0.3}));
  const json& motor = object["motors"][1];
  for (const char* key :
       {"id", "mode", "position", "velocity", "torque", "temperature", "faults", "age_ms"}) {
    EXPECT_TRUE(motor.contains(key)) << key;
  }
  EXPECT_EQ(motor["id"], 2);
  EXPECT_EQ(motor["mode"], "run");
  EXPECT_EQ(motor["faults"], json({"over_temperature"}));
  EXPECT_EQ(motor["age_ms"], 1.5);
  EXPECT_EQ(object["loop"]["overruns"], 4);
}

TEST(StatusJson, ShowsNoFaultAsNull) {
  EXPECT_TRUE(to_json(StatusSnapshot{})["fault"].is_null());
}

TEST(StatusJson, ShowsTheLatchedFaultReason) {
  StatusSnapshot status;
  status.set_fault_reason("motor 2 silent for 25 ms");
  EXPECT_EQ(to_json(status)["fault"], "motor 2 silent for 25 ms");
}

TEST(StatusJson, TruncatesAnOverlongFaultReasonInsteadOfOverflowing) {
  StatusSnapshot status;
  status.set_fault_reason(std::string(1000, 'x'));
  EXPECT_EQ(to_json(status)["fault"].get<std::string>().size(), kMaxFaultReason - 1);
}

TEST(StatusJson, WritesNonFiniteNumbersAsNull) {
  StatusSnapshot status;
  status.rpy_meas[0] = std::numeric_limits<double>::quiet_NaN();
  status.motors[0].torque = std::numeric_limits<double>::infinity();
  const json object = to_json(status);
  EXPECT_TRUE(object["rpy_meas"][0].is_null());
  EXPECT_TRUE(object["motors"][0]["torque"].is_null());
}

TEST(StatusJson, ShowsAMotorWithoutFeedbackYetWithANullAge) {
  EXPECT_TRUE(to_json(StatusSnapshot{})["motors"][0]["age_ms"].is_null());
}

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
  StatusSnapshot status;
  status.state = "ready";
  const json object = json::parse(status_line(status, ""));
  EXPECT_EQ(object["ok"], true);
  EXPECT_EQ(object["state"], "ready");
}

}  // namespace
}  // namespace bytewrist::ipc
