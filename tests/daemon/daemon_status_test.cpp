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

TEST(DaemonStatus, ShowsEachMotorsTemperatureWarningAndTheLimitsOnce) {
  loop::StatusRecord record;
  record.motors[1].temperature_warning = true;
  record.temperature_limit_warning = 80.0;
  record.temperature_limit_fault = 100.0;
  const json status = to_status(record, false);
  EXPECT_EQ(status["temperature_limits"], json({{"warning", 80.0}, {"fault", 100.0}}));
  EXPECT_EQ(status["motors"][0]["temperature_warning"], false);
  EXPECT_EQ(status["motors"][1]["temperature_warning"], true);
  EXPECT_EQ(status["motors"][2]["temperature_warning"], false);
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
  EXPECT_EQ(status["setpoint_expired"], false);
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

// The status object as it was before the record existed, byte for byte (the keys it names keep
// their names, nesting, types and values); the record adds the keys erased here.
TEST(DaemonStatus, KeepsTheKeysItHadBeforeByteForByte) {
  loop::StatusRecord s;
  s.stamp = from_ns(1234567891234LL);
  s.state = control::DaemonState::fault;
  s.fault_latched = true;
  s.fault =
      control::FaultReason{.kind = control::FaultKind::motor_fault_bits, .motor = 1, .bits = 3};
  s.rpy_meas = {0.1, -0.2, std::numeric_limits<double>::quiet_NaN()};
  s.theta_meas = {1.5, 2.25, -3.125};
  s.rpy_cmd = {0.3, 0.4, 0.5};
  s.rpy_target = {0.6, 0.7, 0.8};
  s.setpoint_seen = true;
  s.setpoint_stale = true;
  s.setpoint_age_ms = 12.75;
  for (int i = 0; i < 3; ++i) {
    loop::MotorRecord& m = s.motors[i];
    m.id = 11 + i;
    m.seen = i != 2;
    m.mode = robstride::MotorMode::run;
    m.status_faults = i == 1 ? 0x5 : 0;
    m.fault_word = i == 1 ? 0x9 : 0;
    m.position = 0.125 * (i + 1);
    m.velocity = -0.5 * (i + 1);
    m.torque = i == 0 ? std::numeric_limits<double>::infinity() : 0.0625 * i;
    m.temperature = 30.5 + i;
    m.age_ms = i == 2 ? -1.0 : 1.5 + i;
  }
  s.loop = loop::LoopTiming{.rate_hz = 500,
                            .cycles = 123456789012ULL,
                            .overruns = 17,
                            .period_mean_us = 2000.5,
                            .period_p99_us = 2100.25,
                            .period_max_us = 2500.75,
                            .wake_late_max_us = 55.5};
  s.bus = loop::BusRecord{.state = can::BusState::error_passive,
                          .tx = 1000,
                          .rx = 2000,
                          .tx_dropped = 3,
                          .error_frames = 4,
                          .reply_misses = 42};
  json status = to_status(s, false);
  for (const char* key : {"measured_valid", "rpy_goal", "rpy_setpoint", "setpoint_seen",
                          "setpoint_expired", "trajectory", "version"}) {
    status.erase(key);
  }
  for (const char* key :
       {"skipped_deadlines", "period_us", "wake_late_us", "stalls", "longest_stall_ms"}) {
    status["loop"].erase(key);
  }
  status.erase("temperature_limits");  // ShowsEachMotorsTemperatureWarningAndTheLimitsOnce
  status["bus"].erase("unexpected_frames");
  status["bus"].erase("foreign_frames");
  for (json& motor : status["motors"]) {
    for (const char* key : {"seen", "reply_misses", "cmd_position", "cmd_velocity",
                            "velocity_scale", "velocity_scale_warning", "kp", "kd"}) {
      motor.erase(key);
    }
    motor.erase("temperature_warning");
  }
  EXPECT_EQ(status.dump(),
            R"({"bus":{"error_frames":4,"reply_misses":42,"rx_frames":2000,"state":"passive",)"
            R"("tx_errors":3,"tx_frames":1000},)"
            R"("fault":"motor_fault_bits: motor 2 (id 12) status faults under_voltage,)"
            R"(over_current","loop":{"cycles":123456789012,"overruns":17,)"
            R"("period_max_us":2500.75,"period_mean_us":2000.5,"period_p99_us":2100.25,)"
            R"("rate_hz":500.0,"realtime":false,"wake_latency_max_us":55.5},)"
            R"("motors":[{"age_ms":1.5,"faults":[],"id":11,"mode":"run","position":0.125,)"
            R"("temperature":30.5,"torque":null,"velocity":-0.5},{"age_ms":2.5,)"
            R"("faults":["under_voltage","over_temperature","over_temperature","over_voltage"],)"
            R"("id":12,"mode":"run","position":0.25,"temperature":31.5,"torque":0.0625,)"
            R"("velocity":-1.0},{"age_ms":null,"faults":[],"id":13,"mode":"unknown",)"
            R"("position":0.375,"temperature":32.5,"torque":0.125,"velocity":-1.5}],)"
            R"("rpy_cmd":[0.3,0.4,0.5],"rpy_meas":[0.1,-0.2,null],"rpy_target":[0.6,0.7,0.8],)"
            R"("setpoint_age_ms":12.75,"setpoint_stale":true,"state":"fault",)"
            R"("t":1234.567891234,"theta_meas":[1.5,2.25,-3.125]})");
}

}  // namespace
}  // namespace bytewrist::daemon
