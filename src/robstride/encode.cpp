// Messages to frames. Every field is written explicitly; unused bytes stay 0
// (docs/robstride-protocol.md §3).
#include <cmath>

#include "bytewrist/robstride/protocol.hpp"
#include "bytewrist/robstride/scaling.hpp"
#include "frame_layout.hpp"

namespace bytewrist::robstride {

using namespace detail;

namespace {

// Quantises one field and records whether it had to be clamped.
struct FieldEncoder {
  bool clamped = false;
  bool non_finite = false;

  std::uint16_t operator()(double x, double min, double max) {
    const auto q = float_to_uint(x, min, max);
    if (!q) {
      non_finite = true;
      return 0;
    }
    clamped = clamped || q->clamped;
    return q->code;
  }
};

std::uint16_t host_data2(HostId host) {
  return host;
}

CanFrame command_frame(CommType type, HostId host, MotorId motor, std::uint8_t f_cmd) {
  Data d{};
  for (std::size_t i = 0; i < kCommandMagic.size(); ++i) d[i] = kCommandMagic[i];
  d[6] = f_cmd;
  return extended_frame(make_id(static_cast<std::uint8_t>(type), host_data2(host), motor), d);
}

EncodedFrame unclamped(CanFrame frame) {
  return EncodedFrame{frame, false};
}

}  // namespace

std::string_view EncodeError::message() const {
  switch (kind) {
    case EncodeErrorKind::non_finite_value:
      return "command value is not a finite number";
    case EncodeErrorKind::invalid_motor_id:
      return "motor CAN ID above 127";
    case EncodeErrorKind::invalid_parameter:
      return "parameter write rejected (unknown index, wrong type, non-finite or read-only)";
  }
  return "encode error";
}

Expected<EncodedFrame, EncodeError> encode_operation_control(MotorId motor,
                                                             const OperationCommand& command,
                                                             const ModelRanges& ranges) {
  FieldEncoder field;
  const std::uint16_t torque = field(command.torque, -ranges.torque, ranges.torque);
  Data d{};
  put_be16(d, 0, field(command.position, -ranges.position, ranges.position));
  put_be16(d, 2, field(command.velocity, -ranges.velocity, ranges.velocity));
  put_be16(d, 4, field(command.kp, 0.0, ranges.kp_max));
  put_be16(d, 6, field(command.kd, 0.0, ranges.kd_max));
  if (field.non_finite) return unexpected(EncodeError{EncodeErrorKind::non_finite_value});
  const auto type = static_cast<std::uint8_t>(CommType::operation_control);
  return EncodedFrame{extended_frame(make_id(type, torque, motor), d), field.clamped};
}

Expected<EncodedFrame, EncodeError> encode_feedback(const Feedback& feedback,
                                                    const ModelRanges& ranges) {
  FieldEncoder field;
  Data d{};
  put_be16(d, 0, field(feedback.position, -ranges.position, ranges.position));
  put_be16(d, 2, field(feedback.velocity, -ranges.velocity, ranges.velocity));
  put_be16(d, 4, field(feedback.torque, -ranges.torque, ranges.torque));
  if (!std::isfinite(feedback.temperature)) field.non_finite = true;
  if (field.non_finite) return unexpected(EncodeError{EncodeErrorKind::non_finite_value});
  const double tenths = std::round(feedback.temperature * 10.0);
  const double bounded = std::fmin(std::fmax(tenths, 0.0), 65535.0);
  put_be16(d, 6, static_cast<std::uint16_t>(bounded));
  const auto type = static_cast<std::uint8_t>(feedback.active_report ? CommType::active_report
                                                                     : CommType::feedback);
  const std::uint8_t status =
      status_byte(static_cast<std::uint8_t>(feedback.mode), feedback.faults);
  const auto data2 = static_cast<std::uint16_t>(status << 8 | feedback.motor);
  return EncodedFrame{extended_frame(make_id(type, data2, feedback.host), d),
                      field.clamped || bounded != tenths};
}

CanFrame encode_device_id_request(HostId host, MotorId motor) {
  return extended_frame(make_id(0, host_data2(host), motor));
}

CanFrame encode_enable(HostId host, MotorId motor) {
  return extended_frame(make_id(3, host_data2(host), motor));
}

CanFrame encode_stop(HostId host, MotorId motor, bool clear_fault) {
  Data d{};
  d[0] = clear_fault ? 1 : 0;
  return extended_frame(make_id(4, host_data2(host), motor), d);
}

CanFrame encode_firmware_version_request(HostId host, MotorId motor) {
  Data d{};
  d[1] = kVersionByte1;
  return extended_frame(make_id(4, host_data2(host), motor), d);
}

CanFrame encode_set_zero(HostId host, MotorId motor) {
  Data d{};
  d[0] = 1;
  return extended_frame(make_id(6, host_data2(host), motor), d);
}

Expected<CanFrame, EncodeError> encode_set_can_id(HostId host, MotorId motor, MotorId new_id) {
  if (new_id > kMaxMotorId) return unexpected(EncodeError{EncodeErrorKind::invalid_motor_id});
  return extended_frame(make_id(7, static_cast<std::uint16_t>(new_id << 8 | host), motor));
}

CanFrame encode_read_param(HostId host, MotorId motor, std::uint16_t index) {
  Data d{};
  put_le16(d, 0, index);
  return extended_frame(make_id(17, host_data2(host), motor), d);
}

namespace {
CanFrame write_param_frame(HostId host, MotorId motor, std::uint16_t index, const ParamBytes& raw) {
  Data d{};
  put_le16(d, 0, index);
  for (int i = 0; i < 4; ++i) d[4 + i] = raw[i];
  return extended_frame(make_id(18, host_data2(host), motor), d);
}
}  // namespace

Expected<CanFrame, EncodeError> encode_write_param(HostId host, MotorId motor, std::uint16_t index,
                                                   const ParamValue& value) {
  const auto param = find_param(index);
  if (!param || !check_param_write(*param, value)) {
    return unexpected(EncodeError{EncodeErrorKind::invalid_parameter});
  }
  return write_param_frame(host, motor, index, encode_param_value(value));
}

CanFrame encode_save(HostId host, MotorId motor) {
  return extended_frame(make_id(22, host_data2(host), motor), kSaveMagic);
}

CanFrame encode_set_baud_rate(HostId host, MotorId motor, BaudRate rate) {
  return command_frame(CommType::set_baud_rate, host, motor, static_cast<std::uint8_t>(rate));
}

CanFrame encode_set_active_report(HostId host, MotorId motor, bool on) {
  return command_frame(CommType::active_report, host, motor, on ? 1 : 0);
}

CanFrame encode_set_protocol(HostId host, MotorId motor, Protocol protocol) {
  return command_frame(CommType::set_protocol, host, motor, static_cast<std::uint8_t>(protocol));
}

CanFrame encode_device_id_reply(MotorId motor, const DeviceUid& uid) {
  return extended_frame(make_id(0, motor, kDeviceIdReplyMarker), uid);
}

CanFrame encode_firmware_version(const FirmwareVersion& version) {
  Data d{};
  d[1] = kVersionByte1;
  d[2] = kVersionReplyByte2;
  for (int i = 0; i < 4; ++i) d[3 + i] = version.version[i];
  const std::uint8_t status = status_byte(static_cast<std::uint8_t>(version.mode), version.faults);
  return extended_frame(
      make_id(2, static_cast<std::uint16_t>(status << 8 | version.motor), version.host), d);
}

CanFrame encode_read_param_reply(const ReadParamReply& reply) {
  Data d{};
  if (reply.ok) {
    put_le16(d, 0, reply.index);
    for (int i = 0; i < 4; ++i) d[4 + i] = reply.raw[i];
  }
  const std::uint8_t status = reply.ok ? 0 : 1;
  return extended_frame(
      make_id(17, static_cast<std::uint16_t>(status << 8 | reply.motor), reply.host), d);
}

CanFrame encode_fault_report(const FaultReport& report) {
  Data d{};
  put_le32(d, 0, report.faults);
  put_le32(d, 4, report.warnings);
  return extended_frame(make_id(21, report.motor, report.host), d);
}

Expected<EncodedFrame, EncodeError> encode(const Message& message, const ModelRanges& ranges) {
  return std::visit(
      [&ranges](const auto& m) -> Expected<EncodedFrame, EncodeError> {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, OperationControl>) {
          return encode_operation_control(m.motor, m.command, ranges);
        } else if constexpr (std::is_same_v<T, Feedback>) {
          return encode_feedback(m, ranges);
        } else if constexpr (std::is_same_v<T, SetCanId>) {
          auto f = encode_set_can_id(m.host, m.motor, m.new_id);
          if (!f) return unexpected(f.error());
          return unclamped(*f);
        } else if constexpr (std::is_same_v<T, DeviceIdRequest>) {
          return unclamped(encode_device_id_request(m.host, m.motor));
        } else if constexpr (std::is_same_v<T, Enable>) {
          return unclamped(encode_enable(m.host, m.motor));
        } else if constexpr (std::is_same_v<T, Stop>) {
          return unclamped(encode_stop(m.host, m.motor, m.clear_fault));
        } else if constexpr (std::is_same_v<T, FirmwareVersionRequest>) {
          return unclamped(encode_firmware_version_request(m.host, m.motor));
        } else if constexpr (std::is_same_v<T, SetZero>) {
          return unclamped(encode_set_zero(m.host, m.motor));
        } else if constexpr (std::is_same_v<T, ReadParam>) {
          return unclamped(encode_read_param(m.host, m.motor, m.index));
        } else if constexpr (std::is_same_v<T, WriteParam>) {
          return unclamped(write_param_frame(m.host, m.motor, m.index, m.raw));
        } else if constexpr (std::is_same_v<T, Save>) {
          return unclamped(encode_save(m.host, m.motor));
        } else if constexpr (std::is_same_v<T, SetBaudRate>) {
          return unclamped(encode_set_baud_rate(m.host, m.motor, m.rate));
        } else if constexpr (std::is_same_v<T, SetActiveReport>) {
          return unclamped(encode_set_active_report(m.host, m.motor, m.on));
        } else if constexpr (std::is_same_v<T, SetProtocol>) {
          return unclamped(encode_set_protocol(m.host, m.motor, m.protocol));
        } else if constexpr (std::is_same_v<T, DeviceIdReply>) {
          return unclamped(encode_device_id_reply(m.motor, m.uid));
        } else if constexpr (std::is_same_v<T, FirmwareVersion>) {
          return unclamped(encode_firmware_version(m));
        } else if constexpr (std::is_same_v<T, ReadParamReply>) {
          return unclamped(encode_read_param_reply(m));
        } else {
          static_assert(std::is_same_v<T, FaultReport>);
          return unclamped(encode_fault_report(m));
        }
      },
      message);
}

}  // namespace bytewrist::robstride
