// Every message of the RobStride private protocol (docs/robstride-protocol.md §3), as a value in
// physical units: what decode() yields and encode() takes. Host -> motor requests and motor -> host
// replies alike, so the controller and the emulator share one vocabulary.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <variant>

#include "bytewrist/robstride/params.hpp"

namespace bytewrist::robstride {

using MotorId = std::uint8_t;  // a drive's CAN_ID, 0..127
using HostId = std::uint8_t;   // the controller's ID, default 0xFD

inline constexpr HostId kDefaultHostId = 0xFD;
inline constexpr MotorId kDefaultMotorId = 0x7F;
inline constexpr std::uint8_t kMaxMotorId = 127;
inline constexpr std::uint8_t kDeviceIdReplyMarker = 0xFE;  // destination byte of a type-0 reply

// Communication type: identifier bits 28..24.
enum class CommType : std::uint8_t {
  get_device_id = 0,
  operation_control = 1,
  feedback = 2,
  enable = 3,
  stop = 4,
  set_zero = 6,
  set_can_id = 7,
  read_param = 17,
  write_param = 18,
  fault_feedback = 21,
  save = 22,
  set_baud_rate = 23,
  active_report = 24,
  set_protocol = 25,
};

enum class MotorMode : std::uint8_t { reset = 0, cali = 1, run = 2 };

// The set-points of one operation-control (type 1) frame.
struct OperationCommand {
  double position = 0;  // rad
  double velocity = 0;  // rad/s
  double kp = 0;        // N·m/rad
  double kd = 0;        // N·m·s/rad
  double torque = 0;    // feed-forward, N·m

  friend bool operator==(const OperationCommand&, const OperationCommand&) = default;
};

// ---- host -> motor --------------------------------------------------------------------------

struct DeviceIdRequest {  // type 0
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  friend bool operator==(const DeviceIdRequest&, const DeviceIdRequest&) = default;
};

struct OperationControl {  // type 1: carries no host ID
  MotorId motor = 0;
  OperationCommand command;
  friend bool operator==(const OperationControl&, const OperationControl&) = default;
};

struct Enable {  // type 3
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  friend bool operator==(const Enable&, const Enable&) = default;
};

struct Stop {  // type 4, data 00 (stop) or 01 (stop and clear the latched fault)
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  bool clear_fault = false;
  friend bool operator==(const Stop&, const Stop&) = default;
};

struct FirmwareVersionRequest {  // type 4 with data 00 C4: also stops the motor
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  friend bool operator==(const FirmwareVersionRequest&, const FirmwareVersionRequest&) = default;
};

struct SetZero {  // type 6, data 01
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  friend bool operator==(const SetZero&, const SetZero&) = default;
};

struct SetCanId {  // type 7: the new ID rides in identifier bits 23..16
  HostId host = kDefaultHostId;
  MotorId motor = 0;  // the current ID
  MotorId new_id = 0;
  friend bool operator==(const SetCanId&, const SetCanId&) = default;
};

struct ReadParam {  // type 17 request
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  std::uint16_t index = 0;
  friend bool operator==(const ReadParam&, const ReadParam&) = default;
};

struct WriteParam {  // type 18 (RAM only; type 22 saves)
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  std::uint16_t index = 0;
  ParamBytes raw{};                 // wire bytes 4..7
  std::optional<ParamValue> value;  // typed by the table; empty for an index it does not hold
  friend bool operator==(const WriteParam&, const WriteParam&) = default;
};

struct Save {  // type 22, data 01 02 03 04 05 06 07 08
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  friend bool operator==(const Save&, const Save&) = default;
};

enum class BaudRate : std::uint8_t { b1M = 1, b500k = 2, b250k = 3, b125k = 4 };

struct SetBaudRate {  // type 23 (takes effect after a power cycle)
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  BaudRate rate = BaudRate::b1M;
  friend bool operator==(const SetBaudRate&, const SetBaudRate&) = default;
};

struct SetActiveReport {  // type 24 request: periodic type-24 status on or off
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  bool on = false;
  friend bool operator==(const SetActiveReport&, const SetActiveReport&) = default;
};

enum class Protocol : std::uint8_t { private_protocol = 0, canopen = 1, mit = 2 };

struct SetProtocol {  // type 25 (takes effect after a power cycle)
  HostId host = kDefaultHostId;
  MotorId motor = 0;
  Protocol protocol = Protocol::private_protocol;
  friend bool operator==(const SetProtocol&, const SetProtocol&) = default;
};

// ---- motor -> host --------------------------------------------------------------------------

using DeviceUid = std::array<std::uint8_t, 8>;  // opaque MCU UID: compare as raw bytes

struct DeviceIdReply {  // type 0 reply, addressed to 0xFE (also the answer to types 7, 23, 25)
  MotorId motor = 0;
  DeviceUid uid{};
  friend bool operator==(const DeviceIdReply&, const DeviceIdReply&) = default;
};

struct Feedback {  // type 2 status, or type 24 periodic report (same layout)
  MotorId motor = 0;
  HostId host = kDefaultHostId;
  bool active_report = false;  // type 24 rather than 2
  MotorMode mode = MotorMode::reset;
  std::uint8_t faults = 0;  // status_fault bits (robstride/faults.hpp)
  double position = 0;      // rad
  double velocity = 0;      // rad/s
  double torque = 0;        // N·m
  double temperature = 0;   // °C
  friend bool operator==(const Feedback&, const Feedback&) = default;
};

struct FirmwareVersion {  // type 2 whose payload starts 00 C4 56: the answer to the version read
  MotorId motor = 0;
  HostId host = kDefaultHostId;
  MotorMode mode = MotorMode::reset;
  std::uint8_t faults = 0;
  std::array<std::uint8_t, 4> version{};  // most significant first: 00 03 01 2A = 0.3.1.42
  friend bool operator==(const FirmwareVersion&, const FirmwareVersion&) = default;
};

struct ReadParamReply {  // type 17 reply
  MotorId motor = 0;
  HostId host = kDefaultHostId;
  std::uint16_t index = 0;
  bool ok = true;  // status 00; false = status 01 (unknown index), payload zero
  ParamBytes raw{};
  std::optional<ParamValue> value;  // typed by the table when ok and the index is known
  friend bool operator==(const ReadParamReply&, const ReadParamReply&) = default;
};

struct FaultReport {  // type 21
  MotorId motor = 0;
  HostId host = kDefaultHostId;
  std::uint32_t faults = 0;    // fault_word bits; non-zero = a fault
  std::uint32_t warnings = 0;  // warning_word bits
  friend bool operator==(const FaultReport&, const FaultReport&) = default;
};

using Message =
    std::variant<DeviceIdRequest, OperationControl, Enable, Stop, FirmwareVersionRequest, SetZero,
                 SetCanId, ReadParam, WriteParam, Save, SetBaudRate, SetActiveReport, SetProtocol,
                 DeviceIdReply, Feedback, FirmwareVersion, ReadParamReply, FaultReport>;

// The communication type a message travels as.
CommType comm_type(const Message& message);

// A stable snake_case name: "enable", "stop", "clear_fault", "feedback", "active_report", ...
std::string_view message_name(const Message& message);

// Addressing of a message: the motor it is to or from, and the host (empty where the frame carries
// none: type 1, and the type-0 reply addressed to 0xFE).
MotorId motor_of(const Message& message);
std::optional<HostId> host_of(const Message& message);

std::string_view mode_name(MotorMode mode);  // "reset", "cali", "run"

}  // namespace bytewrist::robstride
