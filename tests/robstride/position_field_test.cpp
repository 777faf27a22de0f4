#include "bytewrist/robstride/position_field.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bytewrist/robstride/models.hpp"
#include "bytewrist/robstride/scaling.hpp"

namespace bytewrist::robstride {
namespace {

const ModelRanges kRs05 = *find_model("RS05");
constexpr double kStep = 2 * 12.57 / 65535;  // one code of the position field

std::uint16_t code_of(double position) {
  return float_to_uint(position, -kRs05.position, kRs05.position)->code;
}

TEST(PositionField, RepeatsEvery65536CodeSteps) {
  EXPECT_DOUBLE_EQ(position_field_period(kRs05), 65536 * kStep);
}

TEST(PositionField, ReportsAPositionInsideTheFieldAsItIs) {
  for (double x : {-12.57, -3.0, 0.0, 1e-9, 6.2, 12.57}) {
    EXPECT_EQ(wrap_to_position_field(x, kRs05), x);
  }
}

TEST(PositionField, WrapsAPositionPastPlusFourPiToTheBottomOfTheField) {
  const double period = position_field_period(kRs05);
  EXPECT_NEAR(wrap_to_position_field(12.57 + 0.5, kRs05), 12.57 + 0.5 - period, 1e-12);
  EXPECT_NEAR(wrap_to_position_field(18.3, kRs05), 18.3 - period, 1e-12);
  EXPECT_LT(wrap_to_position_field(18.3, kRs05), 0.0);
}

TEST(PositionField, WrapsAPositionPastMinusFourPiToTheTopOfTheField) {
  const double period = position_field_period(kRs05);
  EXPECT_NEAR(wrap_to_position_field(-13.0, kRs05), -13.0 + period, 1e-12);
  EXPECT_NEAR(wrap_to_position_field(-3 * period + 1.0, kRs05), 1.0, 1e-9);
}

TEST(PositionField, ItsCodeRunsOnModulo65536LikeTheDrivesCounter) {
  // The code just past the top one is code 0 again, one period on the code after that 1, ...
  const double period = position_field_period(kRs05);
  EXPECT_EQ(code_of(wrap_to_position_field(-12.57 + 65535 * kStep, kRs05)), 65535);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(code_of(wrap_to_position_field(-12.57 + (65536 + k) * kStep, kRs05)), k);
    EXPECT_EQ(code_of(wrap_to_position_field(-12.57 + k * kStep - 2 * period, kRs05)), k);
  }
}

}  // namespace
}  // namespace bytewrist::robstride
