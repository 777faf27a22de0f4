#include "bytewrist/robstride/drive_setup.hpp"

#include <cstdio>
#include <string>
#include <variant>

namespace bytewrist::robstride {

DriveSetup drive_setup(std::uint32_t can_timeout_ticks, float limit_torque) noexcept {
  return {DriveSetting{param::run_mode, std::uint8_t{0}},
          DriveSetting{param::canTimeout, can_timeout_ticks},
          DriveSetting{param::limit_torque, limit_torque}};
}

bool confirms(const DriveSetting& setting, const ReadParamReply& reply) noexcept {
  return reply.ok && reply.index == setting.index && reply.value && *reply.value == setting.value;
}

std::string describe(const DriveSetting& setting) {
  const auto info = find_param(setting.index);
  std::string out = info ? std::string(info->name) : "parameter";
  out += " = ";
  std::visit(
      [&out](auto v) {
        char text[32];
        std::snprintf(text, sizeof text, "%g", static_cast<double>(v));
        out += text;
      },
      setting.value);
  return out;
}

}  // namespace bytewrist::robstride
