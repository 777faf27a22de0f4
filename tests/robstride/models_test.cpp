#include <gtest/gtest.h>

#include "bytewrist/robstride/models.hpp"

namespace bytewrist::robstride {
namespace {

TEST(Models, ListsTheEightModelsOfTheManuals) {
  ASSERT_EQ(all_models().size(), 8u);
  for (const char* name : {"RS00", "RS01", "RS02", "RS03", "RS04", "RS05", "RS06", "EL05"}) {
    EXPECT_TRUE(find_model(name).has_value()) << name;
  }
}

TEST(Models, GivesTheManualRangesNotTheSdkTable) {
  // docs/robstride-protocol.md §5: the SDK's RS03 ±50 rad/s and RS05 ±33 rad/s / ±17 N·m are wrong.
  const ModelRanges rs03 = *find_model("RS03");
  EXPECT_EQ(rs03, (ModelRanges{"RS03", 12.57, 20, 60, 5000, 100, 145}));
  const ModelRanges rs05 = *find_model("RS05");
  EXPECT_EQ(rs05, (ModelRanges{"RS05", 12.57, 50, 5.5, 500, 5, 135}));
}

TEST(Models, GivesEveryModelItsManualRanges) {
  const ModelRanges expected[] = {
      {"EL05", 12.57, 50, 6, 500, 5, 135},     {"RS00", 12.57, 33, 14, 500, 5, 145},
      {"RS01", 12.57, 44, 17, 500, 5, 103},    {"RS02", 12.57, 44, 17, 500, 5, 135},
      {"RS03", 12.57, 20, 60, 5000, 100, 145}, {"RS04", 12.57, 15, 120, 5000, 100, 145},
      {"RS05", 12.57, 50, 5.5, 500, 5, 135},   {"RS06", 12.57, 50, 36, 5000, 100, 145},
  };
  for (const ModelRanges& model : expected) {
    const auto found = find_model(model.name);
    ASSERT_TRUE(found.has_value()) << model.name;
    EXPECT_EQ(*found, model) << model.name;
  }
}

TEST(Models, RejectsAnUnknownModelName) {
  EXPECT_FALSE(find_model("RS07").has_value());
  EXPECT_FALSE(find_model("CyberGear").has_value());
  EXPECT_FALSE(find_model("").has_value());
}

TEST(Models, MatchesNamesExactlyWithoutCaseFolding) {
  EXPECT_FALSE(find_model("rs03").has_value());
  EXPECT_FALSE(find_model("RS03 ").has_value());
}

}  // namespace
}  // namespace bytewrist::robstride
