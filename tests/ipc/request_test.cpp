// parse_request: every request of the protocol, and each way a line can be wrong.
#include <gtest/gtest.h>

#include <string>

#include "bytewrist/ipc/request.hpp"

namespace bytewrist::ipc {
namespace {

RequestErrorKind kind_of(std::string_view line) {
  const auto result = parse_request(line);
  EXPECT_FALSE(result) << "accepted: " << line;
  return result ? RequestErrorKind::bad_field : result.error().kind;
}

TEST(ParseRequest, ReadsStatus) {
  const auto request = parse_request(R"({"cmd":"status"})");
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_EQ(request->command, Command::status);
  EXPECT_EQ(request->id, "");
}

TEST(ParseRequest, ReadsASetpointWithItsThreeAngles) {
  const auto request = parse_request(R"({"cmd":"set","rpy":[0.1,-0.2,3]})");
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_EQ(request->command, Command::set);
  EXPECT_DOUBLE_EQ(request->rpy[0], 0.1);
  EXPECT_DOUBLE_EQ(request->rpy[1], -0.2);
  EXPECT_DOUBLE_EQ(request->rpy[2], 3.0);
}

TEST(ParseRequest, KeepsAFiniteSetpointOutsideTheWorkspaceForTheDaemonToClamp) {
  const auto request = parse_request(R"({"cmd":"set","rpy":[5,0,-20]})");
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_DOUBLE_EQ(request->rpy[0], 5.0);
  EXPECT_DOUBLE_EQ(request->rpy[2], -20.0);
}

TEST(ParseRequest, ReadsASetpointWithoutATimeToLiveAsHeldUntilTheNext) {
  const auto request = parse_request(R"({"cmd":"set","rpy":[0,0,0]})");
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_FALSE(request->ttl);
}

TEST(ParseRequest, ReadsASetpointsTimeToLiveInSeconds) {
  const auto request = parse_request(R"({"cmd":"set","rpy":[0,0.5,0],"ttl":0.05})");
  ASSERT_TRUE(request) << request.error().message;
  ASSERT_TRUE(request->ttl);
  EXPECT_DOUBLE_EQ(*request->ttl, 0.05);
  EXPECT_TRUE(parse_request(R"({"cmd":"set","rpy":[0,0,0],"ttl":10})"));
}

TEST(ParseRequest, RefusesATimeToLiveThatIsNotPositiveFiniteAndAtMostTenSeconds) {
  for (const char* ttl : {"0", "-0.1", "10.001", "1e300", "\"0.1\"", "null", "[0.1]"}) {
    const auto result =
        parse_request(std::string(R"({"cmd":"set","rpy":[0,0,0],"ttl":)") + ttl + "}");
    ASSERT_FALSE(result) << "accepted ttl " << ttl;
    EXPECT_EQ(result.error().kind, RequestErrorKind::bad_field) << ttl;
    EXPECT_EQ(result.error().message,
              "set: ttl must be a number of seconds, more than 0 and at most 10")
        << ttl;
  }
}

TEST(ParseRequest, ReadsEnableDisableAndClearFault) {
  EXPECT_EQ(parse_request(R"({"cmd":"enable"})")->command, Command::enable);
  EXPECT_EQ(parse_request(R"({"cmd":"disable"})")->command, Command::disable);
  EXPECT_EQ(parse_request(R"({"cmd":"clear_fault"})")->command, Command::clear_fault);
}

TEST(ParseRequest, ReadsASubscriptionRate) {
  const auto request = parse_request(R"({"cmd":"subscribe","hz":50})");
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_EQ(request->command, Command::subscribe);
  EXPECT_DOUBLE_EQ(request->hz, 50.0);
}

TEST(ParseRequest, KeepsTheClientIdAsJsonText) {
  EXPECT_EQ(parse_request(R"({"cmd":"status","id":7})")->id, "7");
  EXPECT_EQ(parse_request(R"({"cmd":"status","id":"a"})")->id, "\"a\"");
}

TEST(ParseRequest, RejectsAnIdThatIsNeitherStringNorInteger) {
  EXPECT_EQ(kind_of(R"({"cmd":"status","id":[1]})"), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsMalformedJson) {
  const auto result = parse_request(R"({"cmd":"status")");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().kind, RequestErrorKind::malformed_json);
  EXPECT_EQ(result.error().message.rfind("malformed JSON: ", 0), 0u) << result.error().message;
}

TEST(ParseRequest, RejectsTrailingGarbageAfterTheObject) {
  EXPECT_EQ(kind_of(R"({"cmd":"status"} x)"), RequestErrorKind::malformed_json);
}

TEST(ParseRequest, RejectsANumberThatOverflowsADouble) {
  EXPECT_EQ(kind_of(R"({"cmd":"set","rpy":[1e400,0,0]})"), RequestErrorKind::number_overflow);
}

TEST(ParseRequest, RejectsAHugeSetpoint) {
  const auto result = parse_request(R"({"cmd":"set","rpy":[0,1e300,0]})");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().kind, RequestErrorKind::bad_field);
  EXPECT_EQ(result.error().message, "set: rpy[1] must be a finite number within +-1000 rad");
}

TEST(ParseRequest, RejectsAStringAngle) {
  EXPECT_EQ(kind_of(R"({"cmd":"set","rpy":[0,"0.1",0]})"), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsANullAngle) {
  EXPECT_EQ(kind_of(R"({"cmd":"set","rpy":[0,null,0]})"), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsASetpointOfTwoAngles) {
  const auto result = parse_request(R"({"cmd":"set","rpy":[0,0]})");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().message, "set: rpy must be an array of 3 numbers");
}

TEST(ParseRequest, RejectsASetWithoutRpy) {
  EXPECT_EQ(kind_of(R"({"cmd":"set"})"), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsAJsonValueThatIsNotAnObject) {
  const auto result = parse_request("[1,2,3]");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().kind, RequestErrorKind::not_an_object);
  EXPECT_EQ(result.error().message, "a request is a JSON object, got array");
}

TEST(ParseRequest, RejectsAMissingCmd) {
  EXPECT_EQ(kind_of(R"({"rpy":[0,0,0]})"), RequestErrorKind::bad_command);
}

TEST(ParseRequest, RejectsANumericCmd) {
  EXPECT_EQ(kind_of(R"({"cmd":3})"), RequestErrorKind::bad_command);
}

TEST(ParseRequest, RejectsAnUnknownCmdNamingIt) {
  const auto result = parse_request(R"({"cmd":"reboot","id":4})");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().kind, RequestErrorKind::unknown_command);
  EXPECT_EQ(result.error().message, "unknown cmd \"reboot\"");
  EXPECT_EQ(result.error().id, "4");
}

TEST(ParseRequest, RejectsAFieldTheCommandDoesNotTake) {
  const auto result = parse_request(R"({"cmd":"enable","rpy":[0,0,0]})");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().kind, RequestErrorKind::unknown_field);
  EXPECT_EQ(result.error().message, "enable: unknown field \"rpy\"");
}

TEST(ParseRequest, RejectsASubscriptionFasterThan1000Hz) {
  EXPECT_EQ(kind_of(R"({"cmd":"subscribe","hz":5000})"), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsASubscriptionSlowerThan1Hz) {
  EXPECT_EQ(kind_of(R"({"cmd":"subscribe","hz":0})"), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsASubscriptionWithoutRate) {
  EXPECT_EQ(kind_of(R"({"cmd":"subscribe"})"), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsAnOversizedLine) {
  const std::string line =
      R"({"cmd":"status","id":")" + std::string(kMaxRequestLine, 'x') + R"("})";
  EXPECT_EQ(kind_of(line), RequestErrorKind::too_long);
}

TEST(ParseRequest, HoldsALongLineThatMerelyNamesTrajectoryToTheShortLimit) {
  const std::string line = R"({"cmd":"status","note":"trajectory","pad":")" +
                           std::string(kMaxRequestLine, 'x') + R"(","cmd2":"trajectory"})";
  EXPECT_EQ(kind_of(line), RequestErrorKind::too_long);
}

TEST(ParseRequest, RefusesATrajectoryOfMoreValuesThanItsPointsCanHold) {
  std::string line = R"({"cmd":"trajectory","points":[{"t":0,"rpy":[0,0,0]}],"pad":[)";
  for (std::size_t i = 0; i <= kMaxTrajectoryValues; ++i) line += i ? ",0" : "0";
  line += "]}";
  const auto request = parse_request(line);
  ASSERT_FALSE(request);
  EXPECT_EQ(request.error().kind, RequestErrorKind::bad_field);
  EXPECT_NE(request.error().message.find("JSON values"), std::string::npos)
      << request.error().message;
}

TEST(ParseRequest, RejectsAnEmptyLine) {
  EXPECT_EQ(kind_of(""), RequestErrorKind::malformed_json);
}

TEST(ParseRequest, ReadsATrajectoryWithItsStartAndPoints) {
  const auto request =
      parse_request(R"({"cmd":"trajectory","t0":1234.5,"points":[{"t":0,"rpy":[0.1,0.2,0.3]},)"
                    R"({"t":0.5,"rpy":[-0.1,0,2]}]})");
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_EQ(request->command, Command::trajectory);
  ASSERT_TRUE(request->t0);
  EXPECT_EQ(*request->t0, 1234.5);
  ASSERT_EQ(request->points.size(), 2u);
  EXPECT_EQ(request->points[1].t, 0.5);
  EXPECT_EQ(request->points[1].rpy, (std::array<double, 3>{-0.1, 0.0, 2.0}));
}

TEST(ParseRequest, LeavesATrajectoryStartUnsetWhenOmitted) {
  const auto request = parse_request(R"({"cmd":"trajectory","points":[{"t":0,"rpy":[0,0,0]}]})");
  ASSERT_TRUE(request);
  EXPECT_FALSE(request->t0);
}

std::string trajectory_line(std::size_t points) {
  std::string line = R"({"cmd":"trajectory","points":[)";
  for (std::size_t i = 0; i < points; ++i) {
    if (i > 0) line += ',';
    line += R"({"t":)" + std::to_string(0.001 * static_cast<double>(i)) +
            R"(,"rpy":[0.123456789012345,-0.123456789012345,3.14159265358979]})";
  }
  return line + "]}";
}

TEST(ParseRequest, ReadsTheLargestTrajectoryInOneLineLongerThanAnyOtherRequest) {
  const std::string line = trajectory_line(kMaxTrajectoryPoints);
  EXPECT_GT(line.size(), kMaxRequestLine);
  const auto request = parse_request(line);
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_EQ(request->points.size(), kMaxTrajectoryPoints);
}

TEST(ParseRequest, RejectsATrajectoryOfTooManyPoints) {
  EXPECT_EQ(kind_of(trajectory_line(kMaxTrajectoryPoints + 1)), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsATrajectoryWithoutPoints) {
  EXPECT_EQ(kind_of(R"({"cmd":"trajectory","points":[]})"), RequestErrorKind::bad_field);
  EXPECT_EQ(kind_of(R"({"cmd":"trajectory"})"), RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsTrajectoryTimesThatDoNotIncrease) {
  const auto request = parse_request(
      R"({"cmd":"trajectory","points":[{"t":0.5,"rpy":[0,0,0]},{"t":0.5,"rpy":[0,0,0]}]})");
  ASSERT_FALSE(request);
  EXPECT_EQ(request.error().kind, RequestErrorKind::bad_field);
  EXPECT_EQ(
      request.error().message,
      "trajectory: points[1].t must be a finite number greater than points[0].t, at most 1e9");
}

TEST(ParseRequest, RefusesATrajectoryWhoseTimesOverflowTheLoopsClock) {
  const auto request =
      parse_request(R"({"cmd":"trajectory","t0":1e300,"points":[{"t":0,"rpy":[0,0,0]}]})");
  ASSERT_FALSE(request);
  EXPECT_EQ(request.error().kind, RequestErrorKind::bad_field);
  EXPECT_EQ(request.error().message,
            "trajectory: t0 must be a number of CLOCK_MONOTONIC seconds in [0, 1e9]");
  EXPECT_EQ(kind_of(R"({"cmd":"trajectory","t0":-1,"points":[{"t":0,"rpy":[0,0,0]}]})"),
            RequestErrorKind::bad_field);
  EXPECT_EQ(
      kind_of(R"({"cmd":"trajectory","points":[{"t":0,"rpy":[0,0,0]},{"t":1e300,"rpy":[0,0,0]}]})"),
      RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsATrajectoryStartingBeforeItsT0) {
  EXPECT_EQ(kind_of(R"({"cmd":"trajectory","points":[{"t":-0.1,"rpy":[0,0,0]}]})"),
            RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsATrajectoryPointWithABadPose) {
  EXPECT_EQ(kind_of(R"({"cmd":"trajectory","points":[{"t":0,"rpy":[0,0]}]})"),
            RequestErrorKind::bad_field);
  EXPECT_EQ(kind_of(R"({"cmd":"trajectory","points":[{"t":0,"rpy":[0,"x",0]}]})"),
            RequestErrorKind::bad_field);
  EXPECT_EQ(kind_of(R"({"cmd":"trajectory","points":[{"t":0,"rpy":[0,0,0],"v":1}]})"),
            RequestErrorKind::bad_field);
}

TEST(ParseRequest, RejectsATrajectoryWithANonNumericStart) {
  EXPECT_EQ(kind_of(R"({"cmd":"trajectory","t0":"now","points":[{"t":0,"rpy":[0,0,0]}]})"),
            RequestErrorKind::bad_field);
}

TEST(ParseRequest, HoldsEveryOtherCommandToTheShortLineLimit) {
  const std::string line =
      R"({"cmd":"set","rpy":[0,0,0],"id":")" + std::string(kMaxRequestLine, 'x') + R"("})";
  EXPECT_EQ(kind_of(line), RequestErrorKind::too_long);
}

TEST(ParseRequest, ReadsGainsForOneMotor) {
  const auto request = parse_request(R"({"cmd":"gains","motor":2,"kp":25.5,"kd":0.5})");
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_EQ(request->command, Command::gains);
  EXPECT_EQ(request->motor, 2);
  EXPECT_EQ(request->kp, 25.5);
  EXPECT_EQ(request->kd, 0.5);
}

TEST(ParseRequest, ReadsGainsWithKpAloneLeavingKdUnset) {
  const auto request = parse_request(R"({"cmd":"gains","motor":1,"kp":30})");
  ASSERT_TRUE(request) << request.error().message;
  EXPECT_EQ(request->kp, 30.0);
  EXPECT_FALSE(request->kd);
}

TEST(ParseRequest, RejectsGainsForAnUnknownMotorSayingWhichThereAre) {
  for (const char* line :
       {R"({"cmd":"gains","motor":4,"kp":20})", R"({"cmd":"gains","motor":0,"kp":20})",
        R"({"cmd":"gains","motor":1.5,"kp":20})", R"({"cmd":"gains","kp":20})"}) {
    const auto result = parse_request(line);
    ASSERT_FALSE(result) << line;
    EXPECT_EQ(result.error().kind, RequestErrorKind::bad_field);
    EXPECT_EQ(result.error().message, "gains: motor must be 1, 2 or 3 (as status numbers them)");
  }
}

TEST(ParseRequest, RejectsGainsWithoutAGainOrWithANonNumericOne) {
  EXPECT_EQ(parse_request(R"({"cmd":"gains","motor":1})").error().message,
            "gains: give kp, kd or both");
  EXPECT_EQ(parse_request(R"({"cmd":"gains","motor":1,"kd":"0.4"})").error().message,
            "gains: kd must be a finite number");
  EXPECT_EQ(kind_of(R"({"cmd":"gains","motor":1,"kp":20,"ki":1})"),
            RequestErrorKind::unknown_field);
}

}  // namespace
}  // namespace bytewrist::ipc
