// Writing tuned gains back into a config file: only the six gain values change, in flow or block
// style, comments and everything else kept byte for byte.
#include "bytewrist/config/gains_writer.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace bytewrist::config {
namespace {

const std::array<Gains, 3> kTuned{{{31.5, 0.55}, {20.0, 0.4}, {12.25, 0.3}}};

std::string shipped_text() {
  std::ifstream file(BYTEWRIST_SOURCE_DIR "/config/bytewrist.yaml");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

TEST(WriteGains, ChangesOnlyTheGainsOfTheShippedFlowStyleFile) {
  const std::string before = shipped_text();
  const auto after = write_gains(before, kTuned);
  ASSERT_TRUE(after) << after.error().what();
  std::string expected = before;
  const auto swap = [&expected](const std::string& from, const std::string& to) {
    const auto at = expected.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    expected.replace(at, from.size(), to);
  };
  const std::string motor =
      "model: RS05, direction: 1, zero_offset: 0.0, limit_torque: 5.5, "
      "zero_stored: false,\n     ";
  swap("{id: 1, " + motor + "kp: 20.0, kd: 0.4}", "{id: 1, " + motor + "kp: 31.5, kd: 0.55}");
  swap("{id: 3, " + motor + "kp: 20.0, kd: 0.4}", "{id: 3, " + motor + "kp: 12.25, kd: 0.3}");
  EXPECT_EQ(*after, expected);
}

TEST(WriteGains, KeepsTheCommentsAndLayoutOfABlockStyleFile) {
  const std::string before =
      "# left wrist\n"
      "motors:\n"
      "  - id: 1\n"
      "    kp: 20     # tuned on the bench\n"
      "    kd: 0.4\n"
      "  - id: 2\n"
      "    kd: 0.4\n"
      "    kp: 20\n"
      "  - {id: 3, kp: 20, kd: 0.4}\n";
  const auto after = write_gains(before, kTuned);
  ASSERT_TRUE(after) << after.error().what();
  EXPECT_EQ(*after,
            "# left wrist\n"
            "motors:\n"
            "  - id: 1\n"
            "    kp: 31.5     # tuned on the bench\n"
            "    kd: 0.55\n"
            "  - id: 2\n"
            "    kd: 0.4\n"
            "    kp: 20.0\n"
            "  - {id: 3, kp: 12.25, kd: 0.3}\n");
}

TEST(WriteGains, RefusesAFileWithoutAMotorsGainNamingTheKey) {
  const auto after = write_gains(
      "motors: [{id: 1, kp: 20, kd: 0.4}, {id: 2, kp: 20}, "
      "{id: 3, kp: 20, kd: 0.4}]\n",
      kTuned);
  ASSERT_FALSE(after);
  EXPECT_EQ(after.error().key, "motors[1].kd");
}

TEST(WriteGains, RefusesGainsTheConfigWouldNotAcceptNamingTheKey) {
  std::array<Gains, 3> limp = kTuned;
  limp[2].kp = 0.0;
  const auto after = write_gains(shipped_text(), limp);
  ASSERT_FALSE(after);
  EXPECT_EQ(after.error().key, "motors[2].kp");
}

}  // namespace
}  // namespace bytewrist::config
