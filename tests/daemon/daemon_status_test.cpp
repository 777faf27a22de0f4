// The status object's names come from the modules' own vocabularies: bus states from can's
// to_string, fault bits from the robstride tables; the keys and types of docs/protocol.md, null for
// the unknown, never a NaN.
#include "bytewrist/daemon/status.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "bytewrist/can/bus.hpp"
#include "bytewrist/robstride/faults.hpp"

namespace bytewrist::daemon {
namespace {

using json = nlohmann::json;

json status_with_bus(can::BusState state) {
  loop::StatusRecord record;
  record.bus.state = state;
  return to_status(record, false);
}

TEST(DaemonStatus, NamesEachBusStateByItsOneName) {
  EXPECT_EQ(status_with_bus(can::BusState::ok)["bus"]["state"], "active");
  EXPECT_EQ(status_with_bus(can::BusState::error_warning)["bus"]["state"], "warning");
  EXPECT_EQ(status_with_bus(can::BusState::error_passive)["bus"]["state"], "passive");
  EXPECT_EQ(status_with_bus(can::BusState::bus_off)["bus"]["state"], "bus_off");
  EXPECT_EQ(status_with_bus(can::BusState::interface_down)["bus"]["state"], "down");
  EXPECT_EQ(status_with_bus(can::BusState::error_passive)["bus"]["state"],
            can::to_string(can::BusState::error_passive));
}

TEST(DaemonStatus, ShowsABusRestartedAfterBusOffAsActiveAgain) {
  EXPECT_EQ(status_with_bus(can::BusState::restarted)["bus"]["state"], "active");
}

TEST(DaemonStatus, ListsTheStatusFaultsThenTheFaultWordOfEachMotor) {
  loop::StatusRecord record;
  record.motors[1].status_faults = robstride::status_fault::over_temperature;
  record.motors[1].fault_word =
      robstride::fault_word::under_voltage | robstride::fault_word::stall_overload;
  const json status = to_status(record, false);
  EXPECT_EQ(status["motors"][1]["faults"],
            json({"over_temperature", "under_voltage", "stall_overload"}));
  EXPECT_EQ(status["motors"][0]["faults"], json::array());
}

TEST(DaemonStatus, HasEveryKeyOfTheSpecWithItsType) {
  const json status = to_status(loop::StatusRecord{}, true);
  EXPECT_TRUE(status["t"].is_number());
  EXPECT_EQ(status["state"], "starting");
  for (const char* key : {"rpy_cmd", "rpy_meas", "theta_meas", "rpy_target"}) {
    ASSERT_TRUE(status[key].is_array()) << key;
    EXPECT_EQ(status[key].size(), 3u) << key;
  }
  ASSERT_TRUE(status["motors"].is_array());
  ASSERT_EQ(status["motors"].size(), 3u);
  for (const json& motor : status["motors"]) {
    EXPECT_TRUE(motor["id"].is_number_integer());
    EXPECT_TRUE(motor["mode"].is_string());
    for (const char* key : {"position", "velocity", "torque", "temperature"}) {
      EXPECT_TRUE(motor[key].is_number()) << key;
    }
    EXPECT_TRUE(motor["faults"].is_array());
    EXPECT_TRUE(motor.contains("age_ms"));
  }
  EXPECT_TRUE(status.contains("fault"));
  EXPECT_TRUE(status["setpoint_stale"].is_boolean());
  EXPECT_TRUE(status.contains("setpoint_age_ms"));
  const json& loop = status["loop"];
  EXPECT_TRUE(loop["rate_hz"].is_number());
  EXPECT_TRUE(loop["cycles"].is_number_unsigned());
  EXPECT_TRUE(loop["overruns"].is_number_unsigned());
  for (const char* key :
       {"period_mean_us", "period_p99_us", "period_max_us", "wake_latency_max_us"}) {
    EXPECT_TRUE(loop[key].is_number()) << key;
  }
  EXPECT_EQ(loop["realtime"], true);
  const json& bus = status["bus"];
  EXPECT_TRUE(bus["state"].is_string());
  for (const char* key : {"tx_frames", "rx_frames", "tx_errors", "error_frames", "reply_misses"}) {
    EXPECT_TRUE(bus[key].is_number_unsigned()) << key;
  }
}

TEST(DaemonStatus, ShowsNoFaultAsNullAndALatchedOneByItsReason) {
  loop::StatusRecord record;
  EXPECT_TRUE(to_status(record, false)["fault"].is_null());
  record.motors = {loop::MotorRecord{.id = 1}, loop::MotorRecord{.id = 2},
                   loop::MotorRecord{.id = 3}};
  record.fault_latched = true;
  record.fault = control::FaultReason{.kind = control::FaultKind::motor_silent, .motor = 1};
  EXPECT_EQ(to_status(record, false)["fault"], record.fault.describe({1, 2, 3}));
}

TEST(DaemonStatus, WritesNonFiniteNumbersAsNull) {
  loop::StatusRecord record;
  record.rpy_meas[0] = std::numeric_limits<double>::quiet_NaN();
  record.motors[0].torque = std::numeric_limits<double>::infinity();
  const json status = to_status(record, false);
  EXPECT_TRUE(status["rpy_meas"][0].is_null());
  EXPECT_TRUE(status["motors"][0]["torque"].is_null());
}

TEST(DaemonStatus, ShowsAMotorWithoutFeedbackYetAsUnknownWithANullAge) {
  const json status = to_status(loop::StatusRecord{}, false);
  EXPECT_EQ(status["motors"][0]["mode"], "unknown");
  EXPECT_TRUE(status["motors"][0]["age_ms"].is_null());
  EXPECT_TRUE(status["setpoint_age_ms"].is_null());
}

}  // namespace
}  // namespace bytewrist::daemon
