// Commands outside a model's range are clamped onto the limit and flagged; non-finite commands
// never become a frame.
#include <gtest/gtest.h>

#include <limits>

#include "bytewrist/robstride/protocol.hpp"
#include "robstride/frames.hpp"

namespace bytewrist::robstride {
namespace {

using test::rs03;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

OperationCommand decoded_command(const CanFrame& frame) {
  const auto decoded = decode(frame, Direction::host_to_motor, rs03());
  EXPECT_TRUE(decoded.has_value());
  return std::get<OperationControl>(*decoded).command;
}

TEST(Clamping, ClampsAPositionBeyondTheRangeOntoTheLimitAndFlagsIt) {
  const auto encoded = encode_operation_control(1, {100.0, 0, 0, 0, 0}, rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_TRUE(encoded->clamped);
  EXPECT_DOUBLE_EQ(decoded_command(encoded->frame).position, 12.57);
}

TEST(Clamping, ClampsATorqueBelowTheRangeOntoTheLimitAndFlagsIt) {
  const auto encoded = encode_operation_control(1, {0, 0, 0, 0, -61.0}, rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_TRUE(encoded->clamped);
  EXPECT_DOUBLE_EQ(decoded_command(encoded->frame).torque, -60.0);
}

TEST(Clamping, ClampsANegativeGainOntoZeroAndFlagsIt) {
  const auto encoded = encode_operation_control(1, {0, 0, -5.0, -0.1, 0}, rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_TRUE(encoded->clamped);
  EXPECT_EQ(decoded_command(encoded->frame).kp, 0.0);
  EXPECT_EQ(decoded_command(encoded->frame).kd, 0.0);
}

TEST(Clamping, ClampsAGainAboveTheModelMaximumOntoIt) {
  // 600 N·m/rad is inside RS03's 0..5000 but beyond RS05's 0..500.
  const ModelRanges rs05 = *find_model("RS05");
  const auto encoded = encode_operation_control(1, {0, 0, 600.0, 0, 0}, rs05);
  ASSERT_TRUE(encoded.has_value());
  EXPECT_TRUE(encoded->clamped);
  EXPECT_EQ(encoded->frame.data[4], 0xFF);
  EXPECT_EQ(encoded->frame.data[5], 0xFF);
}

TEST(Clamping, DoesNotFlagACommandInsideTheRange) {
  const auto encoded = encode_operation_control(1, {12.57, -20.0, 5000.0, 100.0, 60.0}, rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_FALSE(encoded->clamped);
}

TEST(Clamping, RejectsANaNInAnyCommandField) {
  for (int field = 0; field < 5; ++field) {
    OperationCommand c;
    double* fields[] = {&c.position, &c.velocity, &c.kp, &c.kd, &c.torque};
    *fields[field] = kNaN;
    const auto encoded = encode_operation_control(1, c, rs03());
    ASSERT_FALSE(encoded.has_value()) << field;
    EXPECT_EQ(encoded.error().kind, EncodeErrorKind::non_finite_value) << field;
  }
}

TEST(Clamping, RejectsAnInfiniteCommandRatherThanClampingIt) {
  const auto encoded = encode_operation_control(1, {0, kInf, 0, 0, 0}, rs03());
  ASSERT_FALSE(encoded.has_value());
  EXPECT_EQ(encoded.error().kind, EncodeErrorKind::non_finite_value);
}

TEST(Clamping, RejectsANonFiniteFeedbackTemperature) {
  Feedback f;
  f.temperature = kNaN;
  EXPECT_FALSE(encode_feedback(f, rs03()).has_value());
}

TEST(Clamping, ClampsANegativeFeedbackTemperatureOntoZeroAndFlagsIt) {
  Feedback f;
  f.temperature = -5.0;
  const auto encoded = encode_feedback(f, rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_TRUE(encoded->clamped);
  EXPECT_EQ(encoded->frame.data[6], 0);
  EXPECT_EQ(encoded->frame.data[7], 0);
}

TEST(Clamping, RejectsANewCanIdAbove127) {
  const auto encoded = encode_set_can_id(0xFD, 0x7F, 0x80);
  ASSERT_FALSE(encoded.has_value());
  EXPECT_EQ(encoded.error().kind, EncodeErrorKind::invalid_motor_id);
}

}  // namespace
}  // namespace bytewrist::robstride
