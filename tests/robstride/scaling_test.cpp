#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bytewrist/robstride/models.hpp"
#include "bytewrist/robstride/scaling.hpp"

namespace bytewrist::robstride {
namespace {

TEST(Scaling, MapsTheRangeEndsOntoTheFirstAndLastCode) {
  EXPECT_EQ(float_to_uint(-20.0, -20.0, 20.0)->code, 0);
  EXPECT_EQ(float_to_uint(20.0, -20.0, 20.0)->code, 65535);
  EXPECT_DOUBLE_EQ(uint_to_float(0, -20.0, 20.0), -20.0);
  EXPECT_DOUBLE_EQ(uint_to_float(65535, -20.0, 20.0), 20.0);
}

TEST(Scaling, MapsZeroOfASymmetricRangeOnto7FFF) {
  EXPECT_EQ(float_to_uint(0.0, -12.57, 12.57)->code, 0x7FFF);
  EXPECT_EQ(float_to_uint(0.0, -60.0, 60.0)->code, 0x7FFF);
}

TEST(Scaling, TruncatesLikeTheManual) {
  // 50 N·m/rad of 0..5000 is 655.35 codes: the manual's (int) cast gives 655, not 656.
  EXPECT_EQ(float_to_uint(50.0, 0.0, 5000.0)->code, 655);
  EXPECT_EQ(float_to_uint(2.0, 0.0, 100.0)->code, 1310);  // 1310.7
}

TEST(Scaling, ClampsAValueAboveTheRangeOntoTheLastCodeAndSaysSo) {
  const auto q = float_to_uint(25.0, -20.0, 20.0);
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(q->code, 65535);
  EXPECT_TRUE(q->clamped);
}

TEST(Scaling, ClampsAValueBelowTheRangeOntoTheFirstCodeAndSaysSo) {
  const auto q = float_to_uint(-1e300, -20.0, 20.0);
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(q->code, 0);
  EXPECT_TRUE(q->clamped);
}

TEST(Scaling, DoesNotFlagAValueInsideTheRange) {
  EXPECT_FALSE(float_to_uint(19.999, -20.0, 20.0)->clamped);
  EXPECT_FALSE(float_to_uint(-20.0, -20.0, 20.0)->clamped);
}

TEST(Scaling, RejectsNaNAndInfinity) {
  EXPECT_FALSE(float_to_uint(std::numeric_limits<double>::quiet_NaN(), -1.0, 1.0).has_value());
  EXPECT_FALSE(float_to_uint(std::numeric_limits<double>::infinity(), -1.0, 1.0).has_value());
  EXPECT_FALSE(float_to_uint(-std::numeric_limits<double>::infinity(), -1.0, 1.0).has_value());
}

TEST(Scaling, SupportsTheTwelveBitFieldsOfTheMitProtocol) {
  EXPECT_EQ(float_to_uint(20.0, -20.0, 20.0, 12)->code, 4095);
  EXPECT_EQ(float_to_uint(0.0, -20.0, 20.0, 12)->code, 2047);
  EXPECT_DOUBLE_EQ(uint_to_float(4095, -20.0, 20.0, 12), 20.0);
}

// Every code of every field of every model survives decode then encode: the codec never drifts
// a code by re-encoding what it decoded (the emulator relies on this).
TEST(Scaling, GivesEveryCodeBackAfterDecodingAndReencodingIt) {
  for (const ModelRanges& m : all_models()) {
    const double fields[][2] = {{-m.position, m.position},
                                {-m.velocity, m.velocity},
                                {-m.torque, m.torque},
                                {0.0, m.kp_max},
                                {0.0, m.kd_max}};
    for (const auto& f : fields) {
      int mismatches = 0;
      for (int u = 0; u <= 65535; ++u) {
        const auto code = static_cast<std::uint16_t>(u);
        const auto q = float_to_uint(uint_to_float(code, f[0], f[1]), f[0], f[1]);
        if (!q || q->code != code) ++mismatches;
      }
      EXPECT_EQ(mismatches, 0) << m.name << " [" << f[0] << ", " << f[1] << "]";
    }
  }
}

}  // namespace
}  // namespace bytewrist::robstride
