// One test per validation rule of the config loader, each expecting its own key and message.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <string>

#include "bytewrist/config/loader.hpp"

namespace bytewrist::config {
namespace {

// A complete, valid configuration; each test breaks one thing in it.
const std::string kValid = R"(can:
  interface: vcan0
  local_frames: trusted
  host_id: 0xFD
  bitrate: 1000000
motors:
  - {id: 1, model: RS05, direction: 1, zero_offset: 0.0, kp: 20.0, kd: 0.4}
  - {id: 2, model: RS05, direction: 1, zero_offset: 0.0, kp: 20.0, kd: 0.4}
  - {id: 3, model: RS05, direction: 1, zero_offset: 0.0, kp: 20.0, kd: 0.4}
geometry:
  R1: 27.35
  R2: 30.0
  h: 27.35
  Rl: 25.0
  l1: 5.0
  l2: 13.68
  tolerance: 0.05
actuation:
  matrix:
    - [1, 0, 0]
    - [-1, 1, 0]
    - [0, -1, 1]
workspace:
  radius: 0.7
  margin: 0.02
limits:
  max_velocity: 3.0
  max_acceleration: 40.0
loop:
  rate_hz: 500
  rt_priority: 80
  cpu: -1
  lock_memory: true
timeouts:
  feedback: 0.02
  setpoint_stale: 0.5
  motor_can_timeout: 0.1
  startup: 0.5
ipc:
  socket: /run/bytewrist/bytewrist.sock
  mode: 0660
  group: ""
  max_clients: 64
recorder:
  path: /var/lib/bytewrist/flight-recorder.csv
  seconds: 5.0
log_level: info
enable_on_start: false
)";

// kValid with the first occurrence of `from` replaced by `to` (which must be found).
std::string with(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: \"" << from << "\" not in the valid config";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

const std::string kMotor2 =
    "  - {id: 2, model: RS05, direction: 1, zero_offset: 0.0, kp: 20.0, kd: 0.4}";

// The error parse_config gives for `yaml`, or a marker when it unexpectedly succeeds.
ConfigError error_of(const std::string& yaml) {
  const auto result = parse_config(yaml);
  if (result) return ConfigError{"<none>", "the config was accepted"};
  return result.error();
}

#define EXPECT_CONFIG_ERROR(yaml, expected_key, expected_message) \
  do {                                                            \
    const ConfigError e = error_of(yaml);                         \
    EXPECT_EQ(e.key, expected_key);                               \
    EXPECT_EQ(e.message, expected_message);                       \
  } while (false)

TEST(ConfigLoader, TakesOtherProgramsFramesAsForeignUnlessTheConfigTrustsThem) {
  EXPECT_EQ(Config{}.can.local_frames, "foreign");
  EXPECT_EQ(Config{}.can.interface, "can0");
  const auto on_can0 = parse_config(with("  interface: vcan0\n  local_frames: trusted",
                                         "  interface: can0\n  local_frames: foreign"));
  ASSERT_TRUE(on_can0) << on_can0.error().what();
  EXPECT_CONFIG_ERROR(with("  local_frames: trusted", "  local_frames: foreign"),
                      "can.local_frames",
                      "must be trusted on a vcan interface (vcan0), where every frame, the "
                      "motors' replies too, is sent from this computer");
  EXPECT_CONFIG_ERROR(with("  local_frames: trusted", "  local_frames: sometimes"),
                      "can.local_frames", "must be foreign or trusted, got \"sometimes\"");
}

TEST(ConfigLoader, AcceptsTheCompleteValidConfigWithItsValues) {
  const auto config = parse_config(kValid);
  ASSERT_TRUE(config) << config.error().what();
  EXPECT_EQ(config->can.host_id, 0xFD);
  EXPECT_EQ(config->motors[2].id, 3);
  EXPECT_DOUBLE_EQ(config->motors[1].kd, 0.4);
  EXPECT_DOUBLE_EQ(config->geometry.l2, 13.68);
  EXPECT_DOUBLE_EQ(config->geometry_tolerance, 0.05);
  EXPECT_DOUBLE_EQ(config->actuation[1][0], -1.0);
  EXPECT_EQ(config->ipc.mode, 0660u);
  EXPECT_EQ(config->loop.cpu, -1);
  EXPECT_TRUE(config->loop.lock_memory);
}

TEST(ConfigLoader, AcceptsTheShippedConfigFile) {
  const auto config = load_config_file(BYTEWRIST_SOURCE_DIR "/config/bytewrist.yaml");
  ASSERT_TRUE(config) << config.error().what();
  EXPECT_EQ(config->motors[0].id, 1);
  EXPECT_EQ(config->motors[0].model, "RS05");
  EXPECT_EQ(config->can.interface, "vcan0");
  EXPECT_DOUBLE_EQ(config->workspace.radius, 0.7);
}

TEST(ConfigLoader, FillsAbsentKeysWithTheStructDefaults) {
  const auto config = parse_config(
      "motors:\n  - {id: 4, kp: 20, kd: 0.4}\n  - {id: 5, kp: 20, kd: 0.4}\n"
      "  - {id: 6, kp: 20, kd: 0.4}\n");
  ASSERT_TRUE(config) << config.error().what();
  const Config defaults;
  EXPECT_EQ(config->motors[1].id, 5);
  EXPECT_EQ(config->motors[1].model, defaults.motors[1].model);
  EXPECT_DOUBLE_EQ(config->loop.rate_hz, defaults.loop.rate_hz);
  EXPECT_EQ(config->ipc.socket, defaults.ipc.socket);
}

TEST(ConfigLoader, ParsesLoadedFileAndTextTheSame) {
  const std::string path = testing::TempDir() + "/bytewrist-config-test.yaml";
  std::ofstream(path) << with("kp: 20.0, kd: 0.4}\n  - {id: 2", "kp: 21.5, kd: 0.4}\n  - {id: 2");
  const auto config = load_config_file(path);
  ASSERT_TRUE(config) << config.error().what();
  EXPECT_DOUBLE_EQ(config->motors[0].kp, 21.5);
}

TEST(ConfigLoader, RejectsAnUnreadableFile) {
  const auto result = load_config_file("/nonexistent/bytewrist.yaml");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().key, "");
  EXPECT_EQ(result.error().message, "cannot read /nonexistent/bytewrist.yaml");
}

TEST(ConfigLoader, ReportsAYamlSyntaxErrorWithItsLine) {
  const ConfigError e = error_of("motors: [\n  {id: 1\n");
  EXPECT_EQ(e.key, "");
  EXPECT_EQ(e.message.rfind("YAML syntax error at line ", 0), 0u) << e.message;
}

TEST(ConfigLoader, RejectsAnEmptyDocument) {
  EXPECT_CONFIG_ERROR("", "", "the configuration is empty (motors are required)");
}

TEST(ConfigLoader, RejectsATopLevelThatIsNotAMap) {
  EXPECT_CONFIG_ERROR("- 1\n- 2\n", "", "must be a map, got a list");
}

TEST(ConfigLoader, RejectsAnUnknownTopLevelKey) {
  EXPECT_CONFIG_ERROR(kValid + "gains: 3\n", "gains", "unknown key");
}

TEST(ConfigLoader, RejectsAnUnknownNestedKey) {
  EXPECT_CONFIG_ERROR(with("  rt_priority: 80", "  rt_prio: 80"), "loop.rt_prio", "unknown key");
}

TEST(ConfigLoader, RejectsAnUnknownMotorKey) {
  EXPECT_CONFIG_ERROR(with("kd: 0.4}\n  - {id: 3", "kd: 0.4, ki: 1}\n  - {id: 3"), "motors[1].ki",
                      "unknown key");
}

TEST(ConfigLoader, RejectsADuplicateKey) {
  EXPECT_CONFIG_ERROR(with("  margin: 0.02", "  margin: 0.02\n  margin: 0.5"), "workspace.margin",
                      "duplicate key");
}

TEST(ConfigLoader, RejectsASectionThatIsNotAMap) {
  EXPECT_CONFIG_ERROR(
      with("recorder:\n  path: /var/lib/bytewrist/flight-recorder.csv\n  seconds: 5.0\n",
           "recorder: 5\n"),
      "recorder", "must be a map, got a scalar");
}

TEST(ConfigLoader, RejectsAQuotedNumber) {
  EXPECT_CONFIG_ERROR(with("  rate_hz: 500", "  rate_hz: \"500\""), "loop.rate_hz",
                      "must be a number, got a quoted string");
}

TEST(ConfigLoader, RejectsTextWhereANumberBelongs) {
  EXPECT_CONFIG_ERROR(with("  radius: 0.7", "  radius: wide"), "workspace.radius",
                      "must be a number, got \"wide\"");
}

TEST(ConfigLoader, RejectsAListWhereANumberBelongs) {
  EXPECT_CONFIG_ERROR(with("  radius: 0.7", "  radius: [0.7]"), "workspace.radius",
                      "must be a number, got a list");
}

TEST(ConfigLoader, RejectsANullValue) {
  EXPECT_CONFIG_ERROR(with("  startup: 0.5", "  startup:"), "timeouts.startup",
                      "must be a number, got null");
}

TEST(ConfigLoader, RejectsAFractionWhereAnIntegerBelongs) {
  EXPECT_CONFIG_ERROR(with("  max_clients: 64", "  max_clients: 6.5"), "ipc.max_clients",
                      "must be an integer, got \"6.5\"");
}

TEST(ConfigLoader, RejectsANonBooleanFlag) {
  EXPECT_CONFIG_ERROR(with("enable_on_start: false", "enable_on_start: 1"), "enable_on_start",
                      "must be true or false, got \"1\"");
}

TEST(ConfigLoader, RejectsAYamlInfinity) {
  EXPECT_CONFIG_ERROR(with("  max_velocity: 3.0", "  max_velocity: .inf"), "limits.max_velocity",
                      "must be a finite number, got .inf");
}

TEST(ConfigLoader, RejectsAYamlNaN) {
  EXPECT_CONFIG_ERROR(with("  l1: 5.0", "  l1: .nan"), "geometry.l1",
                      "must be a finite number, got .nan");
}

TEST(ConfigLoader, RejectsANumberThatOverflowsToInfinity) {
  EXPECT_CONFIG_ERROR(with("  max_acceleration: 40.0", "  max_acceleration: 1e400"),
                      "limits.max_acceleration", "must be a finite number, got 1e400");
}

TEST(ConfigLoader, RejectsAMissingMotorsList) {
  const std::string text = with(
      "motors:\n  - {id: 1, model: RS05, direction: 1, zero_offset: 0.0, kp: 20.0, kd: 0.4}\n" +
          kMotor2 +
          "\n  - {id: 3, model: RS05, direction: 1, zero_offset: 0.0, kp: 20.0, kd: 0.4}\n",
      "");
  EXPECT_CONFIG_ERROR(text, "motors", "is required: one entry per stage, exactly 3 (fail closed)");
}

TEST(ConfigLoader, RejectsMotorsThatAreNotAList) {
  EXPECT_CONFIG_ERROR("motors: {id: 1}\n", "motors", "must be a list of 3 motors");
}

TEST(ConfigLoader, RejectsTwoMotors) {
  EXPECT_CONFIG_ERROR(with(kMotor2 + "\n", ""), "motors", "must list exactly 3 motors, got 2");
}

TEST(ConfigLoader, RejectsFourMotors) {
  EXPECT_CONFIG_ERROR(with(kMotor2, kMotor2 + "\n  - {id: 9}"), "motors",
                      "must list exactly 3 motors, got 4");
}

TEST(ConfigLoader, RejectsAMotorWithoutAnId) {
  EXPECT_CONFIG_ERROR(with("{id: 2, model", "{model"), "motors[1].id", "is required");
}

TEST(ConfigLoader, RejectsDuplicateMotorIds) {
  EXPECT_CONFIG_ERROR(with("{id: 3,", "{id: 1,"), "motors[2].id",
                      "duplicates the ID 1 of motors[0]");
}

TEST(ConfigLoader, RejectsAMotorIdAbove127) {
  EXPECT_CONFIG_ERROR(with("{id: 2,", "{id: 128,"), "motors[1].id",
                      "must be a motor CAN ID 0..127, got 128");
}

TEST(ConfigLoader, RejectsANegativeMotorId) {
  EXPECT_CONFIG_ERROR(with("{id: 2,", "{id: -2,"), "motors[1].id",
                      "must be a motor CAN ID 0..127, got -2");
}

TEST(ConfigLoader, RejectsAMotorIdEqualToTheHostId) {
  EXPECT_CONFIG_ERROR(with("  host_id: 0xFD", "  host_id: 2"), "motors[1].id",
                      "equals can.host_id (2): replies could not be told from requests");
}

TEST(ConfigLoader, RejectsTheReplyMarkerAsHostId) {
  EXPECT_CONFIG_ERROR(with("  host_id: 0xFD", "  host_id: 0xFE"), "can.host_id",
                      "0xFE is the motors' reply marker and cannot be the host ID");
}

TEST(ConfigLoader, RejectsAHostIdBeyondEightBits) {
  EXPECT_CONFIG_ERROR(with("  host_id: 0xFD", "  host_id: 0x1FD"), "can.host_id",
                      "must be 0..255 (an 8-bit node ID), got 509");
}

TEST(ConfigLoader, RejectsAnUnsupportedBitrate) {
  EXPECT_CONFIG_ERROR(with("  bitrate: 1000000", "  bitrate: 800000"), "can.bitrate",
                      "must be one of the RobStride rates 125000, 250000, 500000, 1000000, got "
                      "800000");
}

// 6 frames of up to 160 bits a cycle: 1 kHz needs 960 kbit/s.
TEST(ConfigLoader, RejectsALoopRateTheBusCannotCarry) {
  std::string text = with("  bitrate: 1000000", "  bitrate: 500000");
  text.replace(text.find("rate_hz: 500"), 12, "rate_hz: 1000");
  EXPECT_CONFIG_ERROR(text, "loop.rate_hz",
                      "needs 960 kbit/s of the bus (6 frames of up to 160 bits a cycle), more than "
                      "can.bitrate 500 kbit/s x can.bus_share 1 leaves: at most 520 Hz, got 1000");
}

TEST(ConfigLoader, RejectsALoopRateTooFastForTheWristsShareOfTheBus) {
  const std::string text = with("  bitrate: 1000000", "  bitrate: 1000000\n  bus_share: 0.4");
  EXPECT_EQ(error_of(text).key, "loop.rate_hz");
  const auto config =
      parse_config(with("  bitrate: 1000000", "  bitrate: 1000000\n  bus_share: 0.5"));
  EXPECT_TRUE(config) << config.error().what();
}

TEST(ConfigLoader, RejectsAnOverlongInterfaceName) {
  EXPECT_CONFIG_ERROR(with("  interface: vcan0", "  interface: a_very_long_interface0"),
                      "can.interface",
                      "must be a network interface name of 1 to 15 characters (no whitespace, "
                      "control characters, '/' or ':'), or robstride-usb:DEVICE[@BAUD] (e.g. "
                      "robstride-usb:/dev/ttyUSB0)");
}

// The interface goes into log lines and the service's notify status, one field a line.
TEST(ConfigLoader, RejectsAnInterfaceHoldingANewline) {
  EXPECT_EQ(error_of(with("  interface: vcan0", "  interface: \"vcan0\\nSTATUS=ready\"")).key,
            "can.interface");
}

TEST(ConfigLoader, AcceptsTheUsbCanModuleAsInterfaceAtARateItCarries) {
  std::string text = with("  interface: vcan0", "  interface: robstride-usb:/dev/ttyUSB0");
  for (const auto& [from, to] :
       {std::pair{"rate_hz: 500", "rate_hz: 250"}, std::pair{"margin: 0.02", "margin: 0.03"}}) {
    text.replace(text.find(from), std::string(from).size(), to);
  }
  const auto config = parse_config(text);
  ASSERT_TRUE(config.has_value()) << config.error().what();
  EXPECT_EQ(config->can.interface, "robstride-usb:/dev/ttyUSB0");
}

TEST(ConfigLoader, RefusesARateTheUsbCanModuleCannotCarryAndSaysTheRateItCan) {
  const std::string module = "  interface: robstride-usb:/dev/ttyUSB0";
  EXPECT_CONFIG_ERROR(with("  interface: vcan0", module), "loop.rate_hz",
                      "is more than the USB-CAN module carries at 921600 baud: at most 321 Hz (3 "
                      "commands and 3 replies of 17 bytes on its serial line and up to 2 ms of USB "
                      "delivery a cycle), got 500");
  EXPECT_CONFIG_ERROR(with("  interface: vcan0", module + "@115200"), "loop.rate_hz",
                      "is more than the USB-CAN module carries at 115200 baud: at most 92 Hz (3 "
                      "commands and 3 replies of 17 bytes on its serial line and up to 2 ms of USB "
                      "delivery a cycle), got 500");
}

TEST(ConfigLoader, RejectsAnUnknownMotorModel) {
  EXPECT_CONFIG_ERROR(with("{id: 3, model: RS05", "{id: 3, model: RS07"), "motors[2].model",
                      "unknown motor model \"RS07\" (known: RS00, RS01, RS02, RS03, RS04, RS05, "
                      "RS06, EL05)");
}

TEST(ConfigLoader, RejectsKpBeyondTheModelMaximum) {
  EXPECT_CONFIG_ERROR(with("{id: 2, model: RS05, direction: 1, zero_offset: 0.0, kp: 20.0",
                           "{id: 2, model: RS05, direction: 1, zero_offset: 0.0, kp: 600"),
                      "motors[1].kp", "must be in [0, 500] (the RS05 Kp range), got 600");
}

TEST(ConfigLoader, AcceptsKpUpToTheLargerRangeOfTheBigModels) {
  const auto config =
      parse_config(with("{id: 2, model: RS05, direction: 1, zero_offset: 0.0, kp: 20.0",
                        "{id: 2, model: RS03, direction: 1, zero_offset: 0.0, kp: 600"));
  ASSERT_TRUE(config) << config.error().what();
  EXPECT_DOUBLE_EQ(config->motors[1].kp, 600.0);
}

TEST(ConfigLoader, RejectsANegativeKp) {
  EXPECT_CONFIG_ERROR(with("kp: 20.0, kd: 0.4}\n  - {id: 2", "kp: -1, kd: 0.4}\n  - {id: 2"),
                      "motors[0].kp",
                      "must be positive: a Kp of 0 leaves the enabled wrist limp, got -1");
}

TEST(ConfigLoader, RequiresEveryMotorsGainsAndAPositiveKp) {
  EXPECT_CONFIG_ERROR(with("kp: 20.0, kd: 0.4}\n  - {id: 2", "kd: 0.4}\n  - {id: 2"),
                      "motors[0].kp", "is required");
  EXPECT_CONFIG_ERROR(with("kp: 20.0, kd: 0.4}\n  - {id: 2", "kp: 20.0}\n  - {id: 2"),
                      "motors[0].kd", "is required");
  EXPECT_CONFIG_ERROR(with("kp: 20.0, kd: 0.4}\n  - {id: 2", "kp: 0, kd: 0.4}\n  - {id: 2"),
                      "motors[0].kp",
                      "must be positive: a Kp of 0 leaves the enabled wrist limp, got 0");
}

TEST(ConfigLoader, RejectsKdBeyondTheModelMaximum) {
  EXPECT_CONFIG_ERROR(with("kd: 0.4}\n  - {id: 2", "kd: 5.5}\n  - {id: 2"), "motors[0].kd",
                      "must be in [0, 5] (the RS05 Kd range), got 5.5");
}

TEST(ConfigLoader, TakesTheTemperatureLimitsBelowTheDrivesOwn) {
  EXPECT_DOUBLE_EQ(Config{}.limits.temperature_warning, 80.0);
  EXPECT_DOUBLE_EQ(Config{}.limits.temperature_fault, 100.0);
  const auto config = parse_config(with("  max_acceleration: 40.0",
                                        "  max_acceleration: 40.0\n  temperature_warning: 110\n"
                                        "  temperature_fault: 134.9"));
  ASSERT_TRUE(config) << config.error().what();
  EXPECT_DOUBLE_EQ(config->limits.temperature_warning, 110.0);
  EXPECT_DOUBLE_EQ(config->limits.temperature_fault, 134.9);
}

TEST(ConfigLoader, RefusesATemperatureWarningAtOrAboveTheFault) {
  const std::string limits = "  max_acceleration: 40.0\n  temperature_warning: ";
  EXPECT_CONFIG_ERROR(with("  max_acceleration: 40.0", limits + "100"),
                      "limits.temperature_warning",
                      "must be below limits.temperature_fault (100 °C), got 100");
  EXPECT_CONFIG_ERROR(with("  max_acceleration: 40.0", limits + "0"), "limits.temperature_warning",
                      "must be a positive temperature (°C), got 0");
  EXPECT_CONFIG_ERROR(with("  max_acceleration: 40.0", limits + ".nan"),
                      "limits.temperature_warning", "must be a finite number, got .nan");
}

TEST(ConfigLoader, RefusesATemperatureFaultAtOrAboveAnyDrivesOwnThreshold) {
  const std::string fault = "  max_acceleration: 40.0\n  temperature_fault: ";
  EXPECT_CONFIG_ERROR(with("  max_acceleration: 40.0", fault + "135"), "limits.temperature_fault",
                      "must be below the drive's own over-temperature threshold of motors[0] "
                      "(RS05, 135 °C), so that the daemon stops the wrist first, got 135");
  EXPECT_CONFIG_ERROR(with("  max_acceleration: 40.0", fault + ".inf"), "limits.temperature_fault",
                      "must be a finite number, got .inf");
  // Each motor's own model: an RS01 stops itself at 103 °C.
  std::string rs01 = with("  max_acceleration: 40.0", fault + "120");
  rs01.replace(rs01.find("{id: 3, model: RS05"), 19, "{id: 3, model: RS01");
  EXPECT_CONFIG_ERROR(rs01, "limits.temperature_fault",
                      "must be below the drive's own over-temperature threshold of motors[2] "
                      "(RS01, 103 °C), so that the daemon stops the wrist first, got 120");
}

TEST(ConfigLoader, RejectsADirectionOtherThanPlusOrMinusOne) {
  EXPECT_CONFIG_ERROR(
      with("{id: 3, model: RS05, direction: 1", "{id: 3, model: RS05, direction: 0"),
      "motors[2].direction", "must be 1 or -1, got 0");
}

TEST(ConfigLoader, RejectsAZeroOffsetOutsideThePositionRange) {
  EXPECT_CONFIG_ERROR(with("zero_offset: 0.0, kp: 20.0, kd: 0.4}\n  - {id: 2",
                           "zero_offset: 13, kp: 20.0, kd: 0.4}\n  - {id: 2"),
                      "motors[0].zero_offset",
                      "must lie within the RS05 position range of +-12.57 rad, got 13");
}

TEST(ConfigLoader, RejectsANonPositiveGeometryLength) {
  EXPECT_CONFIG_ERROR(with("  R2: 30.0", "  R2: 0"), "geometry.R2",
                      "must be a positive length (mm), got 0");
}

TEST(ConfigLoader, RejectsGeometryFailingTheArcRelationOfEquation1) {
  EXPECT_CONFIG_ERROR(with("  l2: 13.68", "  l2: 14.0"), "geometry",
                      "fails eq. 1: Rl + l2 = h / cos(theta0): 39 != 38.6787 (tolerance 0.05 mm)");
}

TEST(ConfigLoader, RejectsGeometryFailingThePlatformRelationOfEquation1) {
  EXPECT_CONFIG_ERROR(with("  R2: 30.0", "  R2: 31.0"), "geometry",
                      "fails eq. 1: Rl + l1 = R2: 30 != 31 (tolerance 0.05 mm)");
}

TEST(ConfigLoader, RejectsANonPositiveGeometryTolerance) {
  EXPECT_CONFIG_ERROR(with("  tolerance: 0.05", "  tolerance: 0"), "geometry.tolerance",
                      "must be in (0, 1] mm, got 0");
}

TEST(ConfigLoader, RejectsASingularActuationMatrix) {
  EXPECT_CONFIG_ERROR(with("    - [0, -1, 1]", "    - [-1, 1, 0]"), "actuation.matrix",
                      "is singular (determinant 0): motor positions would not determine the "
                      "linkage angles");
}

TEST(ConfigLoader, RejectsAnActuationRowOfTwoNumbers) {
  EXPECT_CONFIG_ERROR(with("    - [0, -1, 1]", "    - [0, -1]"), "actuation.matrix[2]",
                      "must be a list of 3 numbers");
}

TEST(ConfigLoader, RejectsAnActuationMatrixOfTwoRows) {
  EXPECT_CONFIG_ERROR(with("    - [0, -1, 1]\n", ""), "actuation.matrix",
                      "must be a list of 3 rows");
}

TEST(ConfigLoader, RejectsATextActuationEntry) {
  EXPECT_CONFIG_ERROR(with("    - [0, -1, 1]", "    - [0, x, 1]"), "actuation.matrix[2][1]",
                      "must be a number, got \"x\"");
}

TEST(ConfigLoader, RejectsAZeroWorkspaceRadius) {
  EXPECT_CONFIG_ERROR(with("  radius: 0.7", "  radius: 0"), "workspace.radius",
                      "must be in (0, 0.96] rad, got 0");
}

TEST(ConfigLoader, RejectsAWorkspaceRadiusBeyondTheMechanism) {
  EXPECT_CONFIG_ERROR(with("  radius: 0.7", "  radius: 1.2"), "workspace.radius",
                      "must be in (0, 0.96] rad, got 1.2");
}

TEST(ConfigLoader, RejectsAMarginAsWideAsTheRadius) {
  EXPECT_CONFIG_ERROR(with("  margin: 0.02", "  margin: 0.7"), "workspace.margin",
                      "must be in [0, workspace.radius) = [0, 0.7), got 0.7");
}

TEST(ConfigLoader, RejectsANegativeMargin) {
  EXPECT_CONFIG_ERROR(with("  margin: 0.02", "  margin: -0.01"), "workspace.margin",
                      "must be in [0, workspace.radius) = [0, 0.7), got -0.01");
}

TEST(ConfigLoader, RejectsAMarginThatOneCycleAtTheVelocityLimitWouldCross) {
  // 3 rad/s at 100 Hz moves 0.03 rad a cycle, more than the 0.02 rad margin.
  EXPECT_CONFIG_ERROR(with("  rate_hz: 500", "  rate_hz: 100"), "workspace.margin",
                      "must cover one cycle's motion at limits.max_velocity: at least 0.03 rad (3 "
                      "rad/s at 100 Hz), got 0.02");
}

TEST(ConfigLoader, RejectsAZeroVelocityLimit) {
  EXPECT_CONFIG_ERROR(with("  max_velocity: 3.0", "  max_velocity: 0"), "limits.max_velocity",
                      "must be a positive rate (rad/s), got 0");
}

TEST(ConfigLoader, RejectsANegativeAccelerationLimit) {
  EXPECT_CONFIG_ERROR(with("  max_acceleration: 40.0", "  max_acceleration: -40"),
                      "limits.max_acceleration", "must be a positive rate (rad/s^2), got -40");
}

TEST(ConfigLoader, RejectsALoopRateBelow50Hz) {
  EXPECT_CONFIG_ERROR(with("  rate_hz: 500", "  rate_hz: 10"), "loop.rate_hz",
                      "must be in [50, 2000] Hz, got 10");
}

TEST(ConfigLoader, RejectsALoopRateAbove2000Hz) {
  EXPECT_CONFIG_ERROR(with("  rate_hz: 500", "  rate_hz: 4000"), "loop.rate_hz",
                      "must be in [50, 2000] Hz, got 4000");
}

TEST(ConfigLoader, RejectsARealTimePriorityAbove99) {
  EXPECT_CONFIG_ERROR(with("  rt_priority: 80", "  rt_priority: 100"), "loop.rt_priority",
                      "must be a SCHED_FIFO priority 0..99 (0 = normal scheduling), got 100");
}

TEST(ConfigLoader, RejectsACpuBelowMinusOne) {
  EXPECT_CONFIG_ERROR(with("  cpu: -1", "  cpu: -2"), "loop.cpu",
                      "must be a CPU number 0..1023 or -1 (no pinning), got -2");
}

TEST(ConfigLoader, RejectsAFeedbackTimeoutShorterThanTwoLoopPeriods) {
  EXPECT_CONFIG_ERROR(with("  feedback: 0.02", "  feedback: 0.003"), "timeouts.feedback",
                      "must be at least 2 loop periods (0.004 s at 500 Hz), got 0.003");
}

// Values that would switch a safety check off in effect, or overflow the conversion of seconds to
// integer nanoseconds (near 9.2e9 s), are bounded.
TEST(ConfigLoader, RejectsAFeedbackTimeoutThatLeavesASilentMotorUnnoticed) {
  EXPECT_CONFIG_ERROR(with("  feedback: 0.02", "  feedback: 1e10"), "timeouts.feedback",
                      "must be at most 0.5 s: longer leaves a silent motor unnoticed while the "
                      "others drive the wrist, got 10000000000");
}

TEST(ConfigLoader, RejectsTimeoutsBeyondTheirBounds) {
  EXPECT_EQ(error_of(with("  setpoint_stale: 0.5", "  setpoint_stale: 1e10")).key,
            "timeouts.setpoint_stale");
  EXPECT_EQ(error_of(with("  startup: 0.5", "  startup: 10")).key, "timeouts.startup");
}

TEST(ConfigLoader, RejectsRateAndAccelerationLimitsBeyondTheirBounds) {
  EXPECT_EQ(error_of(with("  max_velocity: 3.0", "  max_velocity: 1e10")).key,
            "limits.max_velocity");
  EXPECT_EQ(error_of(with("  max_acceleration: 40.0", "  max_acceleration: 1e10")).key,
            "limits.max_acceleration");
}

// An RS04 turns at most 15 rad/s: the shipped 6 rad/s asks up to about 16 of a motor.
TEST(ConfigLoader, RejectsARateLimitFasterThanAMotorCanTurn) {
  std::string text = with("id: 2, model: RS05", "id: 2, model: RS04");
  text.replace(text.find("max_velocity: 3.0"), 17, "max_velocity: 6.0");
  const ConfigError e = error_of(text);
  EXPECT_EQ(e.key, "limits.max_velocity");
  EXPECT_EQ(e.message,
            "asks more of motors[1] (RS04, 15 rad/s) than it can turn: at most 5 rad/s (a motor "
            "turns up to about 2.7 times as fast as the platform), got 6");
}

TEST(ConfigLoader, RejectsANonPositiveSetpointStaleness) {
  EXPECT_CONFIG_ERROR(with("  setpoint_stale: 0.5", "  setpoint_stale: 0"),
                      "timeouts.setpoint_stale", "must be positive (s), got 0");
}

TEST(ConfigLoader, RejectsAZeroMotorWatchdog) {
  EXPECT_CONFIG_ERROR(with("  motor_can_timeout: 0.1", "  motor_can_timeout: 0"),
                      "timeouts.motor_can_timeout",
                      "must be positive: 0 disables the motors' own watchdog, got 0");
}

TEST(ConfigLoader, RejectsAMotorWatchdogBeyondItsUint32Count) {
  EXPECT_CONFIG_ERROR(with("  motor_can_timeout: 0.1", "  motor_can_timeout: 300000"),
                      "timeouts.motor_can_timeout",
                      "must fit the motors' uint32 count of 50 us (at most 214748.36475 s), got "
                      "300000");
}

TEST(ConfigLoader, RejectsAMotorWatchdogShorterThanFiveLoopPeriods) {
  EXPECT_CONFIG_ERROR(with("  motor_can_timeout: 0.1", "  motor_can_timeout: 0.005"),
                      "timeouts.motor_can_timeout",
                      "must be at least 5 loop periods (0.01 s at 500 Hz), got 0.005");
}

TEST(ConfigLoader, RejectsANonPositiveStartupTimeout) {
  EXPECT_CONFIG_ERROR(with("  startup: 0.5", "  startup: -1"), "timeouts.startup",
                      "must be positive (s), got -1");
}

TEST(ConfigLoader, ReadsTheSocketModeAsOctal) {
  const auto config = parse_config(with("  mode: 0660", "  mode: 0600"));
  ASSERT_TRUE(config) << config.error().what();
  EXPECT_EQ(config->ipc.mode, 0600u);
}

TEST(ConfigLoader, RejectsASocketModeBeyond0777) {
  EXPECT_CONFIG_ERROR(with("  mode: 0660", "  mode: 01777"), "ipc.mode",
                      "must be a file mode in 0..0777");
}

TEST(ConfigLoader, RejectsASocketModeThatLetsOthersIn) {
  for (const char* mode : {"0666", "0661", "0664", "0772"}) {
    EXPECT_CONFIG_ERROR(with("  mode: 0660", std::string("  mode: ") + mode), "ipc.mode",
                        "must give others no access (0..0770): anyone who can open the socket "
                        "commands the wrist");
  }
}

TEST(ConfigLoader, RejectsASocketModeWithNonOctalDigits) {
  EXPECT_CONFIG_ERROR(with("  mode: 0660", "  mode: 0690"), "ipc.mode",
                      "must be an octal file mode such as 0660, got \"0690\"");
}

TEST(ConfigLoader, RejectsAnEmptySocketPath) {
  EXPECT_CONFIG_ERROR(with("  socket: /run/bytewrist/bytewrist.sock", "  socket: \"\""),
                      "ipc.socket", "must be a socket path of 1 to 107 characters");
}

TEST(ConfigLoader, RejectsZeroMaxClients) {
  EXPECT_CONFIG_ERROR(with("  max_clients: 64", "  max_clients: 0"), "ipc.max_clients",
                      "must be in 1..4096, got 0");
}

TEST(ConfigLoader, RejectsANonPositiveRecorderDuration) {
  EXPECT_CONFIG_ERROR(with("  seconds: 5.0", "  seconds: 0"), "recorder.seconds",
                      "must be in (0, 600] s, got 0");
}

TEST(ConfigLoader, RejectsAnUnknownLogLevel) {
  EXPECT_CONFIG_ERROR(with("log_level: info", "log_level: loud"), "log_level",
                      "must be one of trace, debug, info, warn, error, got \"loud\"");
}

TEST(ConfigLoader, NamesTheKeyAndTheProblemInWhat) {
  const ConfigError e{"motors[1].kp", "must be in [0, 500] (the RS05 Kp range), got 600"};
  EXPECT_EQ(e.what(), "motors[1].kp: must be in [0, 500] (the RS05 Kp range), got 600");
}

TEST(ConfigValidation, ChecksAConfigBuiltInCode) {
  Config config;
  for (int i = 0; i < 3; ++i) {
    config.motors[i].id = i + 1;
    config.motors[i].kp = 20.0;  // required: no default
  }
  EXPECT_TRUE(validate_config(config));
  config.loop.rate_hz = std::numeric_limits<double>::quiet_NaN();
  const auto result = validate_config(config);
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().key, "loop.rate_hz");
}

TEST(ConfigValidation, RejectsAnInfiniteLimitBuiltInCode) {
  Config config;
  for (int i = 0; i < 3; ++i) {
    config.motors[i].id = i + 1;
    config.motors[i].kp = 20.0;  // required: no default
  }
  config.limits.max_velocity = std::numeric_limits<double>::infinity();
  const auto result = validate_config(config);
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().key, "limits.max_velocity");
  EXPECT_EQ(result.error().message, "must be a positive rate (rad/s), got inf");
}

}  // namespace
}  // namespace bytewrist::config
