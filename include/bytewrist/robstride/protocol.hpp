// The RobStride private-protocol codec (docs/robstride-protocol.md §2-§4): messages to and from
// 29-bit CAN frames, byte-exact. Pure: no I/O, no clocks, no logging, no heap; safe in the
// real-time loop. Decoding never trusts the frame: every malformed, foreign or unknown frame is a
// typed DecodeError, never a crash, never a NaN.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "bytewrist/base/can_frame.hpp"
#include "bytewrist/base/expected.hpp"
#include "bytewrist/robstride/messages.hpp"
#include "bytewrist/robstride/models.hpp"

namespace bytewrist::robstride {

// ---- identifier layout: (type << 24) | (data2 << 8) | destination ------------------------------

struct FrameId {
  std::uint8_t type = 0;    // bits 28..24
  std::uint16_t data2 = 0;  // bits 23..8
  std::uint8_t dest = 0;    // bits 7..0

  std::uint8_t high() const { return static_cast<std::uint8_t>(data2 >> 8); }   // bits 23..16
  std::uint8_t low() const { return static_cast<std::uint8_t>(data2 & 0xFF); }  // bits 15..8
};

constexpr std::uint32_t make_id(std::uint8_t type, std::uint16_t data2, std::uint8_t dest) {
  return (std::uint32_t{type} & 0x1F) << 24 | std::uint32_t{data2} << 8 | dest;
}
constexpr FrameId split_id(std::uint32_t id) {
  return FrameId{static_cast<std::uint8_t>((id >> 24) & 0x1F),
                 static_cast<std::uint16_t>((id >> 8) & 0xFFFF), static_cast<std::uint8_t>(id)};
}

// ---- encoding ---------------------------------------------------------------------------------

enum class EncodeErrorKind : std::uint8_t {
  non_finite_value,   // NaN or infinity in a command: never put on the bus
  invalid_motor_id,   // a new CAN ID above 127
  invalid_parameter,  // unknown index, wrong value type, read-only (ParamError says which)
};

struct EncodeError {
  EncodeErrorKind kind;
  std::string_view message() const;
};

struct EncodedFrame {
  CanFrame frame;
  bool clamped = false;  // some value lay outside the model's range and was clamped onto it
};

// Type 1. Out-of-range values are clamped (and flagged); a non-finite value is an error.
Expected<EncodedFrame, EncodeError> encode_operation_control(MotorId motor,
                                                             const OperationCommand& command,
                                                             const ModelRanges& ranges);
// Type 2 / 24 (the emulator's side). Temperature is clamped to 0..6553.5 °C.
Expected<EncodedFrame, EncodeError> encode_feedback(const Feedback& feedback,
                                                    const ModelRanges& ranges);

CanFrame encode_device_id_request(HostId host, MotorId motor);
CanFrame encode_enable(HostId host, MotorId motor);
CanFrame encode_stop(HostId host, MotorId motor, bool clear_fault = false);
CanFrame encode_firmware_version_request(HostId host, MotorId motor);
CanFrame encode_set_zero(HostId host, MotorId motor);
Expected<CanFrame, EncodeError> encode_set_can_id(HostId host, MotorId motor, MotorId new_id);
CanFrame encode_read_param(HostId host, MotorId motor, std::uint16_t index);
// Type 18 of a table parameter: the value must have the parameter's type, be finite and writable.
Expected<CanFrame, EncodeError> encode_write_param(HostId host, MotorId motor, std::uint16_t index,
                                                   const ParamValue& value);
CanFrame encode_save(HostId host, MotorId motor);
CanFrame encode_set_baud_rate(HostId host, MotorId motor, BaudRate rate);
CanFrame encode_set_active_report(HostId host, MotorId motor, bool on);
CanFrame encode_set_protocol(HostId host, MotorId motor, Protocol protocol);

// Replies (the emulator's side).
CanFrame encode_device_id_reply(MotorId motor, const DeviceUid& uid);
CanFrame encode_firmware_version(const FirmwareVersion& version);
CanFrame encode_read_param_reply(const ReadParamReply& reply);  // !ok: zero payload, status 01
CanFrame encode_fault_report(const FaultReport& report);

// Any message. WriteParam and ReadParamReply are encoded from their raw bytes.
Expected<EncodedFrame, EncodeError> encode(const Message& message, const ModelRanges& ranges);

// ---- decoding ---------------------------------------------------------------------------------

enum class DecodeErrorKind : std::uint8_t {
  standard_frame,       // 11-bit identifier: not the private protocol (MIT protocol?)
  wrong_length,         // DLC other than 8
  invalid_identifier,   // bits above bit 28 set: not a 29-bit identifier
  unknown_type,         // a communication type this codec does not know
  wrong_direction,      // e.g. a type-2 status where a request is expected
  malformed_payload,    // a command byte, magic or status value the protocol does not define
  undefined_mode,       // status mode bits = 3
  not_addressed_to_us,  // destination is another motor (emulator) or another host (controller)
  unexpected_motor,     // from a motor the controller does not drive
  unexpected_type,      // a valid message, but not the kind asked for (decode_feedback)
};

struct DecodeError {
  DecodeErrorKind kind;
  std::string_view message() const;
};

enum class Direction : std::uint8_t { host_to_motor, motor_to_host };

// Unused data bytes and identifier bits must be 0 and command bytes defined
// (docs/robstride-protocol.md §3), so a frame that decodes re-encodes to exactly itself (the
// version answer's unspecified last byte aside).

// Decodes a frame known to travel in the given direction. No address checks.
Expected<Message, DecodeError> decode(const CanFrame& frame, Direction direction,
                                      const ModelRanges& ranges);

// Decodes a frame of either direction, for tools reading a bus: types 0, 17 and 24 exist both ways
// and are told apart by the identifier (a type-0 reply goes to 0xFE; motor IDs are <= 127, so a
// byte above 127 is the host's) and by the payload (the type-24 request's 01..06 magic).
Expected<Message, DecodeError> decode(const CanFrame& frame, const ModelRanges& ranges);

// The emulator's side: a request that must be addressed to `motor`.
Expected<Message, DecodeError> decode_request(const CanFrame& frame, MotorId motor,
                                              const ModelRanges& ranges);

// A motor on the controller's bus and its model.
struct BusMotor {
  MotorId id = 0;
  ModelRanges ranges;
};

// The controller's side: a reply that must be addressed to `host` (a type-0 reply: to 0xFE; a
// type-2 status frame: to any host, see decode.cpp) and come from one of `motors`, decoded with
// that motor's ranges.
Expected<Message, DecodeError> decode_reply(const CanFrame& frame, HostId host,
                                            std::span<const BusMotor> motors);

// The motor a frame commands, if it is a command only a host sends (operation control, enable,
// stop, zero, new ID, parameter write, save, baud rate, protocol): identifier bits 0-7 name the
// motor. Reads (17), device-ID requests (0) and report settings (24) command nothing.
std::optional<MotorId> commanded_motor(const CanFrame& frame) noexcept;

// Type 2 / 24 status only: anything else, the firmware-version answer included, is
// unexpected_type.
Expected<Feedback, DecodeError> decode_feedback(const CanFrame& frame, const ModelRanges& ranges);

}  // namespace bytewrist::robstride
