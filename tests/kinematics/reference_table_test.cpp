// The reference values of docs/kinematics.md §8, to 1e-9.
#include <gtest/gtest.h>

#include "bytewrist/kinematics/kinematics.hpp"
#include "kinematics/table1.hpp"

namespace bytewrist::kinematics {
namespace {

struct Reference {
  Eigen::Vector3d rpy, theta, phi;
};

const Reference kReferences[] = {
    {{0, 0, 0}, {0, 4.1887902048, 2.0943951024}, {0, 0, 0}},
    {{0.3, 0, 0},
     {0.3144949685, 4.0583844962, 1.9248778752},
     {0.4311641412, -0.2105158017, -0.2105158017}},
    {{0, 0.3, 0}, {0, 3.9008431138, 2.3823421934}, {0, -0.3703447792, 0.3703447792}},
    {{0, 0, 0.5}, {0.5, 4.6887902048, 2.5943951024}, {0, 0, 0}},
    {{0.48, 0.48, 0},
     {0.2297009505, 3.2596275841, 2.2402878773},
     {0.6178155674, -1.0259165944, 0.2795610019}},
    {{-0.2, 0.5, -0.7},
     {-0.7811189342, 3.1124005667, 2.0933041326},
     {-0.2491356145, -0.4823821215, 0.7901475914}},
};

// The table has 10 decimals; 1e-9 leaves room for its rounding.
constexpr double kTolerance = 1e-9;

class ReferenceTable : public ::testing::TestWithParam<Reference> {};

TEST_P(ReferenceTable, InverseKinematicsMatchesTheTable) {
  const Reference& ref = GetParam();
  const auto ik = test::table1().inverse(ref.rpy);
  ASSERT_TRUE(ik) << ik.error().message();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(ik->theta[i], ref.theta[i], kTolerance) << "theta " << i;
    EXPECT_NEAR(ik->phi[i], ref.phi[i], kTolerance) << "phi " << i;
  }
}

TEST_P(ReferenceTable, ForwardKinematicsMatchesTheTable) {
  const Reference& ref = GetParam();
  const auto fk = test::table1().forward(ref.theta);
  ASSERT_TRUE(fk) << fk.error().message();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(fk->rpy[i], ref.rpy[i], kTolerance) << "rpy " << i;
    EXPECT_NEAR(fk->phi[i], ref.phi[i], kTolerance) << "phi " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Spec, ReferenceTable, ::testing::ValuesIn(kReferences));

}  // namespace
}  // namespace bytewrist::kinematics
