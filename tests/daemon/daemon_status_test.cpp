// The status object's names come from the modules' own vocabularies: bus states from can's
// to_string, fault bits from the robstride tables.
#include "bytewrist/daemon/status.hpp"

#include <gtest/gtest.h>

#include "bytewrist/can/bus.hpp"
#include "bytewrist/robstride/faults.hpp"

namespace bytewrist::daemon {
namespace {

ipc::StatusSnapshot status_with_bus(can::BusState state) {
  loop::LoopSnapshot snapshot;
  snapshot.bus_state = static_cast<std::uint8_t>(state);
  return to_status(snapshot, false);
}

TEST(DaemonStatus, NamesEachBusStateByItsOneName) {
  EXPECT_EQ(status_with_bus(can::BusState::ok).bus.state, "active");
  EXPECT_EQ(status_with_bus(can::BusState::error_warning).bus.state, "warning");
  EXPECT_EQ(status_with_bus(can::BusState::error_passive).bus.state, "passive");
  EXPECT_EQ(status_with_bus(can::BusState::bus_off).bus.state, "bus_off");
  EXPECT_EQ(status_with_bus(can::BusState::interface_down).bus.state, "down");
  EXPECT_EQ(status_with_bus(can::BusState::error_passive).bus.state,
            can::to_string(can::BusState::error_passive));
}

TEST(DaemonStatus, ShowsABusRestartedAfterBusOffAsActiveAgain) {
  EXPECT_EQ(status_with_bus(can::BusState::restarted).bus.state, "active");
}

TEST(DaemonStatus, ListsTheStatusFaultsThenTheFaultWordOfEachMotor) {
  loop::LoopSnapshot snapshot;
  snapshot.motors[1].status_faults = robstride::status_fault::over_temperature;
  snapshot.motors[1].fault_word =
      robstride::fault_word::under_voltage | robstride::fault_word::stall_overload;
  const ipc::StatusSnapshot status = to_status(snapshot, false);
  const ipc::MotorStatus& motor = status.motors[1];
  ASSERT_EQ(motor.fault_count, 3u);
  EXPECT_EQ(motor.faults[0], "over_temperature");
  EXPECT_EQ(motor.faults[1], "under_voltage");
  EXPECT_EQ(motor.faults[2], "stall_overload");
  EXPECT_EQ(status.motors[0].fault_count, 0u);
}

}  // namespace
}  // namespace bytewrist::daemon
