// Frames to messages. Checks run from the cheapest and most general (frame format) to the most
// specific (payload), so every frame gets the first thing wrong with it as its error.
#include <algorithm>

#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "bytewrist/robstride/scaling.hpp"
#include "frame_layout.hpp"

namespace bytewrist::robstride {

using namespace detail;

namespace {

using Result = Expected<Message, DecodeError>;

Unexpected<DecodeError> fail(DecodeErrorKind kind) {
  return unexpected(DecodeError{kind});
}

bool is_known_type(std::uint8_t type) {
  switch (static_cast<CommType>(type)) {
    case CommType::get_device_id:
    case CommType::operation_control:
    case CommType::feedback:
    case CommType::enable:
    case CommType::stop:
    case CommType::set_zero:
    case CommType::set_can_id:
    case CommType::read_param:
    case CommType::write_param:
    case CommType::fault_feedback:
    case CommType::save:
    case CommType::set_baud_rate:
    case CommType::active_report:
    case CommType::set_protocol:
      return true;
  }
  return false;
}

// Types that only ever travel one way.
bool is_reply_only(std::uint8_t type) {
  return type == static_cast<std::uint8_t>(CommType::feedback) ||
         type == static_cast<std::uint8_t>(CommType::fault_feedback);
}
bool is_request_only(std::uint8_t type) {
  switch (static_cast<CommType>(type)) {
    case CommType::get_device_id:
    case CommType::read_param:
    case CommType::active_report:
    case CommType::feedback:
    case CommType::fault_feedback:
      return false;
    default:
      return true;
  }
}

// Format checks every private-protocol frame must pass.
Status<DecodeError> check_format(const CanFrame& frame) {
  if (!frame.extended) return fail(DecodeErrorKind::standard_frame);
  if (frame.len != 8) return fail(DecodeErrorKind::wrong_length);
  if (frame.id > 0x1FFFFFFFu) return fail(DecodeErrorKind::invalid_identifier);
  if (!is_known_type(split_id(frame.id).type)) return fail(DecodeErrorKind::unknown_type);
  return Ok{};
}

// Byte 7 of types 23, 24 and 25 is free: the maker's sample program sends 0x08 there ("meaning
// unknown"), so it is not checked (and not kept: bytewrist sends 00).
bool has_command_magic(const Data& d) {
  return std::equal(kCommandMagic.begin(), kCommandMagic.end(), d.begin());
}

std::optional<ParamValue> typed_value(std::uint16_t index, const ParamBytes& raw) {
  const auto param = find_param(index);
  if (!param) return std::nullopt;
  return decode_param_value(param->type, raw);
}

// Unused bytes are 0 (docs/robstride-protocol.md §3); a frame with anything else there is not one
// we understand.
bool zero_from(const Data& d, std::size_t first) {
  return std::all_of(d.begin() + static_cast<std::ptrdiff_t>(first), d.end(),
                     [](std::uint8_t b) { return b == 0; });
}

ParamBytes value_bytes(const Data& d) {
  return {d[4], d[5], d[6], d[7]};
}

Result decode_request_payload(const CanFrame& frame) {
  const FrameId id = split_id(frame.id);
  const Data& d = frame.data;
  const HostId host = id.low();
  const MotorId motor = id.dest;
  const auto type = static_cast<CommType>(id.type);
  // Bits 23..16 of a request carry nothing except in types 1 (torque) and 7 (new ID).
  if (type != CommType::operation_control && type != CommType::set_can_id && id.high() != 0) {
    return fail(DecodeErrorKind::malformed_payload);
  }
  switch (type) {
    case CommType::get_device_id:
      if (!zero_from(d, 0)) return fail(DecodeErrorKind::malformed_payload);
      return Message{DeviceIdRequest{host, motor}};
    case CommType::enable:
      if (!zero_from(d, 0)) return fail(DecodeErrorKind::malformed_payload);
      return Message{Enable{host, motor}};
    case CommType::stop:
      if (d[0] == 0 && d[1] == kVersionByte1 && zero_from(d, 2)) {
        return Message{FirmwareVersionRequest{host, motor}};
      }
      if (d[0] > 1 || !zero_from(d, 1)) return fail(DecodeErrorKind::malformed_payload);
      return Message{Stop{host, motor, d[0] == 1}};
    case CommType::set_zero:
      if (d[0] != 1 || !zero_from(d, 1)) return fail(DecodeErrorKind::malformed_payload);
      return Message{SetZero{host, motor}};
    case CommType::set_can_id:
      if (id.high() > kMaxMotorId || !zero_from(d, 0)) {
        return fail(DecodeErrorKind::malformed_payload);
      }
      return Message{SetCanId{host, motor, id.high()}};
    case CommType::read_param:
      if (!zero_from(d, 2)) return fail(DecodeErrorKind::malformed_payload);
      return Message{ReadParam{host, motor, get_le16(d, 0)}};
    case CommType::write_param: {
      if (d[2] != 0 || d[3] != 0) return fail(DecodeErrorKind::malformed_payload);
      const std::uint16_t index = get_le16(d, 0);
      const ParamBytes raw = value_bytes(d);
      return Message{WriteParam{host, motor, index, raw, typed_value(index, raw)}};
    }
    case CommType::save:
      if (d != kSaveMagic) return fail(DecodeErrorKind::malformed_payload);
      return Message{Save{host, motor}};
    case CommType::set_baud_rate:
      if (!has_command_magic(d) || d[6] < 1 || d[6] > 4) {
        return fail(DecodeErrorKind::malformed_payload);
      }
      return Message{SetBaudRate{host, motor, static_cast<BaudRate>(d[6])}};
    case CommType::active_report:
      if (!has_command_magic(d) || d[6] > 1) return fail(DecodeErrorKind::malformed_payload);
      return Message{SetActiveReport{host, motor, d[6] == 1}};
    case CommType::set_protocol:
      if (!has_command_magic(d) || d[6] > 2) return fail(DecodeErrorKind::malformed_payload);
      return Message{SetProtocol{host, motor, static_cast<Protocol>(d[6])}};
    default:
      return fail(DecodeErrorKind::wrong_direction);
  }
}

Result decode_operation_control(const CanFrame& frame, const ModelRanges& r) {
  const FrameId id = split_id(frame.id);
  const Data& d = frame.data;
  OperationCommand c;
  c.position = uint_to_float(get_be16(d, 0), -r.position, r.position);
  c.velocity = uint_to_float(get_be16(d, 2), -r.velocity, r.velocity);
  c.kp = uint_to_float(get_be16(d, 4), 0.0, r.kp_max);
  c.kd = uint_to_float(get_be16(d, 6), 0.0, r.kd_max);
  c.torque = uint_to_float(id.data2, -r.torque, r.torque);
  return Message{OperationControl{id.dest, c}};
}

Result decode_status(const CanFrame& frame, const ModelRanges& r) {
  const FrameId id = split_id(frame.id);
  const Data& d = frame.data;
  const std::uint8_t mode_bits = id.high() >> 6;
  if (mode_bits > static_cast<std::uint8_t>(MotorMode::run)) {
    return fail(DecodeErrorKind::undefined_mode);
  }
  const auto mode = static_cast<MotorMode>(mode_bits);
  const auto faults = static_cast<std::uint8_t>(id.high() & status_fault::all);
  const bool report = id.type == static_cast<std::uint8_t>(CommType::active_report);
  // The version answer shares type 2; its prefix must be checked before reading a pose.
  if (!report && d[0] == 0 && d[1] == kVersionByte1 && d[2] == kVersionReplyByte2) {
    return Message{FirmwareVersion{id.low(), id.dest, mode, faults, {d[3], d[4], d[5], d[6]}}};
  }
  Feedback f;
  f.motor = id.low();
  f.host = id.dest;
  f.active_report = report;
  f.mode = mode;
  f.faults = faults;
  f.position = uint_to_float(get_be16(d, 0), -r.position, r.position);
  f.velocity = uint_to_float(get_be16(d, 2), -r.velocity, r.velocity);
  f.torque = uint_to_float(get_be16(d, 4), -r.torque, r.torque);
  f.temperature = get_be16(d, 6) / 10.0;
  return Message{f};
}

Result decode_reply_payload(const CanFrame& frame, const ModelRanges& ranges) {
  const FrameId id = split_id(frame.id);
  const Data& d = frame.data;
  switch (static_cast<CommType>(id.type)) {
    case CommType::get_device_id:
      if (id.dest != kDeviceIdReplyMarker || id.high() != 0) {
        return fail(DecodeErrorKind::malformed_payload);
      }
      return Message{DeviceIdReply{id.low(), d}};
    case CommType::feedback:
    case CommType::active_report:
      return decode_status(frame, ranges);
    case CommType::read_param: {
      // Status 01 (failed read) comes with an all-zero payload (docs/robstride-protocol.md §3 and
      // §9 row 15).
      if (id.high() > 1 || d[2] != 0 || d[3] != 0 || (id.high() == 1 && !zero_from(d, 0))) {
        return fail(DecodeErrorKind::malformed_payload);
      }
      ReadParamReply reply;
      reply.motor = id.low();
      reply.host = id.dest;
      reply.ok = id.high() == 0;
      reply.index = get_le16(d, 0);
      reply.raw = value_bytes(d);
      if (reply.ok) reply.value = typed_value(reply.index, reply.raw);
      return Message{reply};
    }
    case CommType::fault_feedback:
      if (id.high() != 0) return fail(DecodeErrorKind::malformed_payload);
      return Message{FaultReport{id.low(), id.dest, get_le32(d, 0), get_le32(d, 4)}};
    default:
      return fail(DecodeErrorKind::wrong_direction);
  }
}

Result decode_checked(const CanFrame& frame, Direction direction, const ModelRanges& ranges) {
  const std::uint8_t type = split_id(frame.id).type;
  if (direction == Direction::host_to_motor) {
    if (is_reply_only(type)) return fail(DecodeErrorKind::wrong_direction);
    if (type == static_cast<std::uint8_t>(CommType::operation_control)) {
      return decode_operation_control(frame, ranges);
    }
    return decode_request_payload(frame);
  }
  if (is_request_only(type)) return fail(DecodeErrorKind::wrong_direction);
  return decode_reply_payload(frame, ranges);
}

// The direction of a frame seen on a bus, for the types that exist both ways (see the header).
Direction guess_direction(const CanFrame& frame) {
  const FrameId id = split_id(frame.id);
  switch (static_cast<CommType>(id.type)) {
    case CommType::feedback:
    case CommType::fault_feedback:
      return Direction::motor_to_host;
    case CommType::get_device_id:
      return id.dest == kDeviceIdReplyMarker ? Direction::motor_to_host : Direction::host_to_motor;
    case CommType::read_param:
      if (id.dest > kMaxMotorId) return Direction::motor_to_host;
      if (id.low() > kMaxMotorId) return Direction::host_to_motor;
      return id.high() != 0 ? Direction::motor_to_host : Direction::host_to_motor;
    case CommType::active_report:
      return id.high() == 0 && has_command_magic(frame.data) ? Direction::host_to_motor
                                                             : Direction::motor_to_host;
    default:
      return Direction::host_to_motor;
  }
}

}  // namespace

std::string_view DecodeError::message() const {
  switch (kind) {
    case DecodeErrorKind::standard_frame:
      return "standard (11-bit) frame: not the RobStride private protocol";
    case DecodeErrorKind::wrong_length:
      return "data length is not 8";
    case DecodeErrorKind::invalid_identifier:
      return "identifier wider than 29 bits";
    case DecodeErrorKind::unknown_type:
      return "unknown communication type";
    case DecodeErrorKind::wrong_direction:
      return "frame travels the other way (request/reply)";
    case DecodeErrorKind::malformed_payload:
      return "command, magic or status bytes undefined";
    case DecodeErrorKind::undefined_mode:
      return "status mode bits are 3 (undefined)";
    case DecodeErrorKind::not_addressed_to_us:
      return "frame is addressed to another node";
    case DecodeErrorKind::unexpected_motor:
      return "frame from a motor not on this bus";
    case DecodeErrorKind::unexpected_type:
      return "not the message kind expected";
  }
  return "decode error";
}

Result decode(const CanFrame& frame, Direction direction, const ModelRanges& ranges) {
  if (auto ok = check_format(frame); !ok) return unexpected(ok.error());
  return decode_checked(frame, direction, ranges);
}

Result decode(const CanFrame& frame, const ModelRanges& ranges) {
  if (auto ok = check_format(frame); !ok) return unexpected(ok.error());
  return decode_checked(frame, guess_direction(frame), ranges);
}

Result decode_request(const CanFrame& frame, MotorId motor, const ModelRanges& ranges) {
  if (auto ok = check_format(frame); !ok) return unexpected(ok.error());
  const FrameId id = split_id(frame.id);
  if (is_reply_only(id.type)) return fail(DecodeErrorKind::wrong_direction);
  if (id.dest != motor) return fail(DecodeErrorKind::not_addressed_to_us);
  return decode_checked(frame, Direction::host_to_motor, ranges);
}

Result decode_reply(const CanFrame& frame, HostId host, std::span<const BusMotor> motors) {
  if (auto ok = check_format(frame); !ok) return unexpected(ok.error());
  const FrameId id = split_id(frame.id);
  if (is_request_only(id.type)) return fail(DecodeErrorKind::wrong_direction);
  const bool device_id = id.type == static_cast<std::uint8_t>(CommType::get_device_id);
  const bool to_us = id.dest == (device_id ? kDeviceIdReplyMarker : host);
  // A type-1 command names no host, and a drive addresses its status reply to the last host that
  // named itself: after another host has read one of its parameters, the replies to this host's
  // commands carry that host's ID. Whatever its host byte, a status frame is the drive's state
  // (a firmware-version reply, also type 2, answers only the host that asked).
  if (!to_us && id.type != static_cast<std::uint8_t>(CommType::feedback)) {
    return fail(DecodeErrorKind::not_addressed_to_us);
  }
  const auto motor = std::find_if(motors.begin(), motors.end(),
                                  [&id](const BusMotor& m) { return m.id == id.low(); });
  if (motor == motors.end()) return fail(DecodeErrorKind::unexpected_motor);
  auto decoded = decode_checked(frame, Direction::motor_to_host, motor->ranges);
  if (!to_us && decoded && !std::holds_alternative<Feedback>(*decoded)) {
    return fail(DecodeErrorKind::not_addressed_to_us);
  }
  return decoded;
}

std::optional<MotorId> commanded_motor(const CanFrame& frame) noexcept {
  if (!frame.extended) return std::nullopt;
  switch (static_cast<CommType>((frame.id >> 24) & 0x1F)) {
    case CommType::operation_control:
    case CommType::enable:
    case CommType::stop:
    case CommType::set_zero:
    case CommType::set_can_id:
    case CommType::write_param:
    case CommType::save:
    case CommType::set_baud_rate:
    case CommType::set_protocol: {
      const auto motor = static_cast<MotorId>(frame.id & 0xFF);
      if (motor <= 127) return motor;
      return std::nullopt;
    }
    default:
      return std::nullopt;
  }
}

Expected<Feedback, DecodeError> decode_feedback(const CanFrame& frame, const ModelRanges& ranges) {
  if (auto ok = check_format(frame); !ok) return unexpected(ok.error());
  const std::uint8_t type = split_id(frame.id).type;
  if (type != static_cast<std::uint8_t>(CommType::feedback) &&
      type != static_cast<std::uint8_t>(CommType::active_report)) {
    return fail(DecodeErrorKind::unexpected_type);
  }
  if (guess_direction(frame) == Direction::host_to_motor) {  // a type-24 on/off request
    return fail(DecodeErrorKind::unexpected_type);
  }
  auto message = decode_status(frame, ranges);
  if (!message) return unexpected(message.error());
  if (const Feedback* f = std::get_if<Feedback>(&*message)) return *f;
  return fail(DecodeErrorKind::unexpected_type);
}

}  // namespace bytewrist::robstride
