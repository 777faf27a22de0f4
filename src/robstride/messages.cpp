#include "bytewrist/robstride/messages.hpp"

#include <type_traits>

namespace bytewrist::robstride {

namespace {

template <class T>
constexpr bool has_host_v = requires(const T& m) {
  m.host;
};

}  // namespace

CommType comm_type(const Message& message) {
  return std::visit(
      [](const auto& m) -> CommType {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, DeviceIdRequest> || std::is_same_v<T, DeviceIdReply>) {
          return CommType::get_device_id;
        } else if constexpr (std::is_same_v<T, OperationControl>) {
          return CommType::operation_control;
        } else if constexpr (std::is_same_v<T, Enable>) {
          return CommType::enable;
        } else if constexpr (std::is_same_v<T, Stop> || std::is_same_v<T, FirmwareVersionRequest>) {
          return CommType::stop;
        } else if constexpr (std::is_same_v<T, SetZero>) {
          return CommType::set_zero;
        } else if constexpr (std::is_same_v<T, SetCanId>) {
          return CommType::set_can_id;
        } else if constexpr (std::is_same_v<T, ReadParam> || std::is_same_v<T, ReadParamReply>) {
          return CommType::read_param;
        } else if constexpr (std::is_same_v<T, WriteParam>) {
          return CommType::write_param;
        } else if constexpr (std::is_same_v<T, Save>) {
          return CommType::save;
        } else if constexpr (std::is_same_v<T, SetBaudRate>) {
          return CommType::set_baud_rate;
        } else if constexpr (std::is_same_v<T, SetActiveReport>) {
          return CommType::active_report;
        } else if constexpr (std::is_same_v<T, SetProtocol>) {
          return CommType::set_protocol;
        } else if constexpr (std::is_same_v<T, Feedback>) {
          return m.active_report ? CommType::active_report : CommType::feedback;
        } else if constexpr (std::is_same_v<T, FirmwareVersion>) {
          return CommType::feedback;
        } else {
          static_assert(std::is_same_v<T, FaultReport>);
          return CommType::fault_feedback;
        }
      },
      message);
}

std::string_view message_name(const Message& message) {
  return std::visit(
      [](const auto& m) -> std::string_view {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, DeviceIdRequest>) return "get_device_id";
        if constexpr (std::is_same_v<T, OperationControl>) return "operation_control";
        if constexpr (std::is_same_v<T, Enable>) return "enable";
        if constexpr (std::is_same_v<T, Stop>) return m.clear_fault ? "clear_fault" : "stop";
        if constexpr (std::is_same_v<T, FirmwareVersionRequest>) return "firmware_version_request";
        if constexpr (std::is_same_v<T, SetZero>) return "set_zero";
        if constexpr (std::is_same_v<T, SetCanId>) return "set_can_id";
        if constexpr (std::is_same_v<T, ReadParam>) return "read_param";
        if constexpr (std::is_same_v<T, WriteParam>) return "write_param";
        if constexpr (std::is_same_v<T, Save>) return "save";
        if constexpr (std::is_same_v<T, SetBaudRate>) return "set_baud_rate";
        if constexpr (std::is_same_v<T, SetActiveReport>) return "set_active_report";
        if constexpr (std::is_same_v<T, SetProtocol>) return "set_protocol";
        if constexpr (std::is_same_v<T, DeviceIdReply>) return "device_id_reply";
        if constexpr (std::is_same_v<T, Feedback>)
          return m.active_report ? "active_report" : "feedback";
        if constexpr (std::is_same_v<T, FirmwareVersion>) return "firmware_version";
        if constexpr (std::is_same_v<T, ReadParamReply>) return "read_param_reply";
        if constexpr (std::is_same_v<T, FaultReport>) return "fault_feedback";
      },
      message);
}

MotorId motor_of(const Message& message) {
  return std::visit([](const auto& m) { return m.motor; }, message);
}

std::optional<HostId> host_of(const Message& message) {
  return std::visit(
      [](const auto& m) -> std::optional<HostId> {
        if constexpr (has_host_v<std::decay_t<decltype(m)>>) {
          return m.host;
        } else {
          return std::nullopt;
        }
      },
      message);
}

std::string_view mode_name(MotorMode mode) {
  switch (mode) {
    case MotorMode::reset:
      return "reset";
    case MotorMode::cali:
      return "cali";
    case MotorMode::run:
      return "run";
  }
  return "undefined";
}

}  // namespace bytewrist::robstride
