#include "drive_state_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bytewrist/robstride/params.hpp"

namespace bytewrist::emu_program {
namespace rs = robstride;

namespace {

std::string index_key(std::uint16_t index) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%04X", index);
  return text;
}

}  // namespace

Expected<std::vector<std::optional<KeptDrive>>, std::string> load_drive_state(
    const std::string& path) {
  std::vector<std::optional<KeptDrive>> drives;
  std::ifstream in(path);
  if (!in) return drives;
  try {
    const nlohmann::json state = nlohmann::json::parse(in);
    for (const auto& entry : state.at("drives")) {
      if (entry.is_null()) {
        drives.emplace_back();
        continue;
      }
      KeptDrive kept;
      kept.flash.id = entry.at("id").get<std::uint8_t>();
      kept.flash.zero_offset = entry.at("zero_offset").get<double>();
      kept.shaft_angle = entry.at("shaft_angle").get<double>();
      for (const auto& [key, value] : entry.at("params").items()) {
        const auto index = static_cast<std::uint16_t>(std::stoul(key, nullptr, 16));
        auto info = rs::find_param(index);
        if (!info) continue;
        const auto raw = value.get<std::uint32_t>();
        const rs::ParamBytes bytes{
            static_cast<std::uint8_t>(raw), static_cast<std::uint8_t>(raw >> 8),
            static_cast<std::uint8_t>(raw >> 16), static_cast<std::uint8_t>(raw >> 24)};
        kept.flash.params[index] = rs::decode_param_value(info->type, bytes);
      }
      drives.emplace_back(std::move(kept));
    }
  } catch (const std::exception& e) {
    return unexpected(path + ": not a drive state file (" + e.what() + ")");
  }
  return drives;
}

Status<std::string> save_drive_state(const std::string& path,
                                     const std::vector<emu::EmulatedMotor>& motors) {
  nlohmann::json drives = nlohmann::json::array();
  for (const emu::EmulatedMotor& motor : motors) {
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [index, value] : motor.flash().params) {
      const rs::ParamBytes b = rs::encode_param_value(value);
      params[index_key(index)] = std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 |
                                 std::uint32_t{b[2]} << 16 | std::uint32_t{b[3]} << 24;
    }
    drives.push_back({{"id", motor.flash().id},
                      {"zero_offset", motor.flash().zero_offset},
                      {"shaft_angle", motor.shaft_angle()},
                      {"params", params}});
  }
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << nlohmann::json{{"drives", drives}}.dump(1) << "\n";
    if (!out) return unexpected("cannot write " + temporary);
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) return unexpected("cannot replace " + path + ": " + error.message());
  return Ok{};
}

}  // namespace bytewrist::emu_program
