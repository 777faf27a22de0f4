// The design relations of eq. 1 and the other checks of a Geometry.
#include <gtest/gtest.h>

#include <limits>

#include "bytewrist/kinematics/geometry_validation.hpp"
#include "bytewrist/kinematics/kinematics.hpp"

namespace bytewrist::kinematics {
namespace {

TEST(GeometryValidation, AcceptsTable1) {
  EXPECT_TRUE(validate_geometry(Geometry{}));
}

TEST(GeometryValidation, NamesTheSlantRelationWhenL2IsWrong) {
  Geometry g;
  g.l2 = 14.0;
  const auto ok = validate_geometry(g, 0.05);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().relation, "Rl + l2 = h / cos(theta0)");
  EXPECT_NE(ok.error().message().find("39 != 38.6787"), std::string::npos) << ok.error().message();
  EXPECT_NE(ok.error().message().find("tolerance 0.05 mm"), std::string::npos);
}

TEST(GeometryValidation, NamesThePlatformRelationWhenR2IsWrong) {
  Geometry g;
  g.R2 = 30.2;
  const auto ok = validate_geometry(g, 0.05);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().relation, "Rl + l1 = R2");
}

TEST(GeometryValidation, AcceptsAnErrorWithinTheTolerance) {
  Geometry g;
  g.R2 = 30.04;
  EXPECT_TRUE(validate_geometry(g, 0.05));
}

TEST(GeometryValidation, RejectsANonPositiveLength) {
  Geometry g;
  g.h = -27.35;
  const auto ok = validate_geometry(g);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().relation, "h > 0");
}

TEST(GeometryValidation, RejectsANonFiniteLength) {
  Geometry g;
  g.R1 = std::numeric_limits<double>::quiet_NaN();
  const auto ok = validate_geometry(g);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().relation, "R1 > 0");
}

TEST(GeometryValidation, RejectsANegativeTolerance) {
  const auto ok = validate_geometry(Geometry{}, -1.0);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().relation, "tolerance >= 0");
}

TEST(GeometryValidation, KinematicsCannotBeBuiltFromABadGeometry) {
  Geometry g;
  g.l1 = 6.0;
  const auto kinematics = Kinematics::create(g);
  ASSERT_FALSE(kinematics);
  EXPECT_EQ(kinematics.error().relation, "Rl + l1 = R2");
}

}  // namespace
}  // namespace bytewrist::kinematics
