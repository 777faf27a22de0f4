// Start-up of the motors, fail closed (runs before the loop, not real-time): for each configured
// motor in stage order, find it (type 0 device-ID request), check that it answers in the private
// protocol and read its run_mode (type 17), stop it (type 4), write run_mode = 0 (operation
// control) while stopped, its canTimeout (50 µs ticks) so that a dead daemon stops it, and its
// torque limit (robstride::DriveSetup, as every enable does), each read back, and take its
// measured position from the last status reply. Then FK of the measured pose and the
// plausibility check (inside the workspace, FK converges on the home branch, away from a
// singularity). Any failure is a StartupError that names the motor and the step.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/can/bus.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/control/controller.hpp"
#include "bytewrist/robstride/drive_setup.hpp"

namespace bytewrist::daemon {

enum class StartupErrc : std::uint8_t {
  kNoDeviceId,           // no answer to the device-ID request: missing, unpowered, another ID
  kNoParameterRead,      // answers type 0 but not a private-protocol read (MIT or CANopen?)
  kNoStopReply,          // no answer to the stop frame
  kSettingNotConfirmed,  // a DriveSetup write unanswered, or its read-back not its value
  kMotorFaults,          // the motor reports fault bits
  kStillRunning,         // still in run mode after the stop frame
  kImplausiblePose,      // the measured pose failed the plausibility check
  kSendFailed,           // the bus refused a frame to the motor (send_error says why)
  kReceiveFailed,        // the bus failed while waiting for its reply (receive_error says why)
};

struct StartupError {
  StartupErrc code = StartupErrc::kNoDeviceId;
  int stage = -1;                     // 0..2: the motor at fault (its stage), -1 for the pose
  int motor_id = 0;                   // its CAN ID
  std::string interface {};           // the CAN interface asked on
  double timeout = 0.0;               // how long each step waited for a reply (s)
  std::uint32_t value = 0;            // kMotorFaults: status bits
  robstride::DriveSetting setting{};  // kSettingNotConfirmed
  control::PlausibilityError plausibility{};  // kImplausiblePose
  can::SendError send_error{};                // kSendFailed
  can::ReceiveError receive_error{};          // kReceiveFailed
  int local_frames_ignored = 0;  // frames from other programs on this computer, not replies

  // e.g. "motor 3 (id 3) did not answer the device-ID request (type 0) within 0.5 s on can0: ..."
  std::string message() const;
};

struct StartedMotor {
  int id = 0;
  int run_mode_before = 0;  // what the motor was in before we set operation control
  double position = 0.0;    // measured (rad)
};

struct StartupReport {
  std::array<StartedMotor, 3> motors{};
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // measured pose
};

Expected<StartupReport, StartupError> start_up_motors(can::CanBus& bus,
                                                      const config::Config& config,
                                                      control::Controller& controller);

}  // namespace bytewrist::daemon
