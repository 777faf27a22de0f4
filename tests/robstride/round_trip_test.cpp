// Physical value -> frame -> physical value over each model's full ranges: the error stays within
// one code step, range·2/65535 (truncation loses less than one step).
#include <gtest/gtest.h>

#include <string>

#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::robstride {
namespace {

constexpr int kSteps = 2000;

double step_of(double span) {
  return span / 65535.0;
}

// kSteps + 1 values spread over [min, max], ends included.
double sample(double min, double max, int i) {
  return min + (max - min) * i / kSteps;
}

class ModelRoundTrip : public ::testing::TestWithParam<ModelRanges> {};

TEST_P(ModelRoundTrip, OperationControlComesBackWithinOneCodeStep) {
  const ModelRanges& m = GetParam();
  for (int i = 0; i <= kSteps; ++i) {
    // Each field walks its range; the fields are offset so that they do not move in lockstep.
    const OperationCommand sent{
        sample(-m.position, m.position, i), sample(-m.velocity, m.velocity, kSteps - i),
        sample(0, m.kp_max, (i * 7) % (kSteps + 1)), sample(0, m.kd_max, (i * 13) % (kSteps + 1)),
        sample(-m.torque, m.torque, (i * 3) % (kSteps + 1))};
    const auto encoded = encode_operation_control(0x05, sent, m);
    ASSERT_TRUE(encoded.has_value());
    ASSERT_FALSE(encoded->clamped) << i;
    const auto decoded = decode(encoded->frame, Direction::host_to_motor, m);
    ASSERT_TRUE(decoded.has_value()) << decoded.error().message();
    const OperationCommand& got = std::get<OperationControl>(*decoded).command;
    EXPECT_NEAR(got.position, sent.position, step_of(2 * m.position)) << i;
    EXPECT_NEAR(got.velocity, sent.velocity, step_of(2 * m.velocity)) << i;
    EXPECT_NEAR(got.kp, sent.kp, step_of(m.kp_max)) << i;
    EXPECT_NEAR(got.kd, sent.kd, step_of(m.kd_max)) << i;
    EXPECT_NEAR(got.torque, sent.torque, step_of(2 * m.torque)) << i;
  }
}

TEST_P(ModelRoundTrip, FeedbackComesBackWithinOneCodeStep) {
  const ModelRanges& m = GetParam();
  for (int i = 0; i <= kSteps; ++i) {
    Feedback sent;
    sent.motor = 0x03;
    sent.host = 0xFD;
    sent.mode = MotorMode::run;
    sent.position = sample(-m.position, m.position, i);
    sent.velocity = sample(-m.velocity, m.velocity, kSteps - i);
    sent.torque = sample(-m.torque, m.torque, (i * 3) % (kSteps + 1));
    sent.temperature = 0.1 * i;  // exact to the tenth: the field's resolution
    const auto encoded = encode_feedback(sent, m);
    ASSERT_TRUE(encoded.has_value());
    ASSERT_FALSE(encoded->clamped) << i;
    const auto got = decode_feedback(encoded->frame, m);
    ASSERT_TRUE(got.has_value()) << got.error().message();
    EXPECT_NEAR(got->position, sent.position, step_of(2 * m.position)) << i;
    EXPECT_NEAR(got->velocity, sent.velocity, step_of(2 * m.velocity)) << i;
    EXPECT_NEAR(got->torque, sent.torque, step_of(2 * m.torque)) << i;
    EXPECT_NEAR(got->temperature, sent.temperature, 1e-9) << i;
  }
}

TEST_P(ModelRoundTrip, FeedbackKeepsModeAndEveryFaultBit) {
  const ModelRanges& m = GetParam();
  for (MotorMode mode : {MotorMode::reset, MotorMode::cali, MotorMode::run}) {
    for (std::uint8_t faults = 0; faults <= status_fault::all; ++faults) {
      Feedback sent;
      sent.motor = 0x7F;
      sent.mode = mode;
      sent.faults = faults;
      sent.active_report = faults % 2 == 0;
      const auto encoded = encode_feedback(sent, m);
      ASSERT_TRUE(encoded.has_value());
      const auto got = decode_feedback(encoded->frame, m);
      ASSERT_TRUE(got.has_value());
      EXPECT_EQ(got->mode, mode);
      EXPECT_EQ(got->faults, faults);
      EXPECT_EQ(got->active_report, sent.active_report);
      EXPECT_EQ(got->motor, 0x7F);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, ModelRoundTrip, ::testing::ValuesIn(all_models()),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace bytewrist::robstride
