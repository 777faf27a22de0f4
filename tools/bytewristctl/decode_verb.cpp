// bytewristctl decode: RobStride private-protocol frames, given as cansend `ID#DATA` arguments or
// as candump lines on stdin (both `candump -L` and the default format), decoded one object per
// frame. A CAN frame that is not RobStride private protocol (another node's on a shared bus, a
// standard 11-bit frame, a malformed payload) gives an object with "type": null and "error", and
// decoding goes on. The USB-CAN module's AT packets are read too (--at, or input that starts with
// the 41 54 lead): hex bytes, one packet or a whole capture (arguments, or lines on stdin, a packet
// may span lines); bytes that are no packet are skipped, as the module's receiver does. The exit
// status is 1 only if some input was not a CAN frame at all.
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bytewrist/config/loader.hpp"
#include "bytewrist/robstride/at_packet.hpp"
#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/frame_text.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {
namespace {

namespace rs = bytewrist::robstride;
using Json = nlohmann::ordered_json;

// Which model's ranges decode a frame: --model for all frames, else the model of the frame's
// motor in --config, else RS05 (the shipped config's model).
struct ModelChoice {
  rs::ModelRanges fallback = *rs::find_model("RS05");
  std::map<rs::MotorId, rs::ModelRanges> per_motor;

  const rs::ModelRanges& for_motor(rs::MotorId motor) const {
    const auto it = per_motor.find(motor);
    return it == per_motor.end() ? fallback : it->second;
  }
};

std::string hex(unsigned value, int digits) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "0x%0*X", digits, value);
  return buffer;
}

std::string hex_bytes(const std::uint8_t* bytes, std::size_t n) {
  std::string out;
  char buffer[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buffer, sizeof buffer, "%02X", bytes[i]);
    out += buffer;
  }
  return out;
}

Json bit_names_json(std::span<const rs::NamedBit> table, std::uint32_t word) {
  Json names = Json::array();
  rs::for_each_bit_name(table, word,
                        [&names](std::string_view name) { names.push_back(std::string(name)); });
  return names;
}

Json value_json(const std::optional<rs::ParamValue>& value) {
  if (!value) return nullptr;
  return std::visit(
      [](auto v) -> Json {
        if constexpr (std::is_same_v<decltype(v), float>) {
          return static_cast<double>(v);
        } else {
          return static_cast<long long>(v);
        }
      },
      *value);
}

void add_param(Json& out, std::uint16_t index) {
  out["index"] = hex(index, 4);
  const auto param = rs::find_param(index);
  out["param"] = param ? Json(std::string(param->name)) : Json(nullptr);
}

void add_status(Json& out, rs::MotorMode mode, std::uint8_t faults) {
  out["mode"] = std::string(rs::mode_name(mode));
  out["faults"] = bit_names_json(rs::status_fault_names(), faults);
}

std::string_view baud_name(rs::BaudRate rate) {
  switch (rate) {
    case rs::BaudRate::b1M:
      return "1M";
    case rs::BaudRate::b500k:
      return "500k";
    case rs::BaudRate::b250k:
      return "250k";
    case rs::BaudRate::b125k:
      return "125k";
  }
  return "?";
}

std::string_view protocol_name(rs::Protocol protocol) {
  switch (protocol) {
    case rs::Protocol::private_protocol:
      return "private";
    case rs::Protocol::canopen:
      return "canopen";
    case rs::Protocol::mit:
      return "mit";
  }
  return "?";
}

// The fields particular to each kind of message.
void add_fields(Json& out, const rs::Message& message) {
  std::visit(
      [&out](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, rs::OperationControl>) {
          out["position"] = m.command.position;
          out["velocity"] = m.command.velocity;
          out["kp"] = m.command.kp;
          out["kd"] = m.command.kd;
          out["torque"] = m.command.torque;
        } else if constexpr (std::is_same_v<T, rs::Feedback>) {
          add_status(out, m.mode, m.faults);
          out["position"] = m.position;
          out["velocity"] = m.velocity;
          out["torque"] = m.torque;
          out["temperature"] = m.temperature;
        } else if constexpr (std::is_same_v<T, rs::FirmwareVersion>) {
          add_status(out, m.mode, m.faults);
          const auto& v = m.version;
          out["version"] = std::to_string(v[0]) + "." + std::to_string(v[1]) + "." +
                           std::to_string(v[2]) + "." + std::to_string(v[3]);
        } else if constexpr (std::is_same_v<T, rs::DeviceIdReply>) {
          out["uid"] = hex_bytes(m.uid.data(), m.uid.size());
        } else if constexpr (std::is_same_v<T, rs::SetCanId>) {
          out["new_id"] = m.new_id;
        } else if constexpr (std::is_same_v<T, rs::ReadParam>) {
          add_param(out, m.index);
          out["value"] = nullptr;
        } else if constexpr (std::is_same_v<T, rs::ReadParamReply>) {
          add_param(out, m.index);
          out["ok"] = m.ok;
          out["value"] = value_json(m.value);
          out["raw"] = hex_bytes(m.raw.data(), m.raw.size());
        } else if constexpr (std::is_same_v<T, rs::WriteParam>) {
          add_param(out, m.index);
          out["value"] = value_json(m.value);
          out["raw"] = hex_bytes(m.raw.data(), m.raw.size());
        } else if constexpr (std::is_same_v<T, rs::FaultReport>) {
          out["faults"] = bit_names_json(rs::fault_word_names(), m.faults);
          out["warnings"] = bit_names_json(rs::warning_word_names(), m.warnings);
          out["fault_word"] = hex(m.faults, 8);
          out["warning_word"] = hex(m.warnings, 8);
        } else if constexpr (std::is_same_v<T, rs::SetBaudRate>) {
          out["baud_rate"] = std::string(baud_name(m.rate));
        } else if constexpr (std::is_same_v<T, rs::SetActiveReport>) {
          out["on"] = m.on;
        } else if constexpr (std::is_same_v<T, rs::SetProtocol>) {
          out["protocol"] = std::string(protocol_name(m.protocol));
        }
      },
      message);
}

Json error_object(Json id, std::string_view input, std::string_view error) {
  Json out;
  out["id"] = std::move(id);
  out["type"] = nullptr;
  out["input"] = std::string(input);
  out["error"] = std::string(error);
  return out;
}

Json frame_id(const CanFrame& frame) {
  return hex(frame.id, frame.extended ? 8 : 3);
}

Json decode_frame(const CanFrame& frame, std::string_view input, const ModelChoice& models) {
  // The motor is known only once decoded; decode again if its model differs from the fallback.
  auto decoded = rs::decode(frame, models.fallback);
  const rs::ModelRanges* ranges = &models.fallback;
  if (decoded) {
    ranges = &models.for_motor(rs::motor_of(*decoded));
    if (!(*ranges == models.fallback)) decoded = rs::decode(frame, *ranges);
  }
  if (!decoded) return error_object(frame_id(frame), input, decoded.error().message());
  const rs::Message& message = *decoded;
  Json out;
  out["id"] = frame_id(frame);
  out["type"] = static_cast<int>(rs::split_id(frame.id).type);
  out["name"] = std::string(rs::message_name(message));
  out["motor"] = rs::motor_of(message);
  const auto host = rs::host_of(message);
  out["host"] = host ? Json(*host) : Json(nullptr);
  out["frame"] = std::string(rs::format_cansend(frame).view());
  const auto type = rs::comm_type(message);
  if (type == rs::CommType::operation_control || type == rs::CommType::feedback ||
      type == rs::CommType::active_report) {
    out["model"] = std::string(ranges->name);
  }
  add_fields(out, message);
  return out;
}

std::string text_value(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.4f", value.get<double>());
    return buffer;
  }
  if (value.is_array()) {
    std::string joined;
    for (const Json& item : value) joined += (joined.empty() ? "" : ",") + text_value(item);
    return joined.empty() ? "none" : joined;
  }
  return value.dump();
}

// A readable line: the frame, its name, then the other fields as key=value.
std::string text_line(const Json& out) {
  std::string line =
      out.contains("frame") ? out["frame"].get<std::string>() : out["input"].get<std::string>();
  if (out["type"].is_null()) return line + "  error: " + out["error"].get<std::string>();
  line += "  " + out["name"].get<std::string>();
  for (const auto& [key, value] : out.items()) {
    if (key == "id" || key == "frame" || key == "name") continue;
    line += "  " + key + "=" + text_value(value);
  }
  return line;
}

class Printer {
 public:
  explicit Printer(bool json) : json_(json) {}

  // A CAN frame, decoded or not: what a bus carries, whatever its protocol.
  void print_frame(const Json& out) { print(out); }

  // Input that is not a CAN frame: bad input, for the exit status.
  void print_not_a_frame(const Json& out) {
    not_frames_ = true;
    print(out);
  }

  int exit_code() const { return not_frames_ ? kExitError : 0; }

 private:
  void print(const Json& out) {
    const std::string line = json_ ? out.dump() : text_line(out);
    std::fputs(line.c_str(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);  // one line per frame as it comes, for `candump | bytewristctl decode`
  }

  bool json_;
  bool not_frames_ = false;
};

template <class Parse>
void decode_text(std::string_view text, Parse parse, const ModelChoice& models, Printer& printer) {
  const auto frame = parse(text);
  if (!frame) {
    printer.print_not_a_frame(error_object(nullptr, text, frame.error().message()));
    return;
  }
  printer.print_frame(decode_frame(*frame, text, models));
}

// "41 54 90 07 ..." (spaces, colons or commas between bytes, or none) as bytes; empty when the text
// holds anything but whole hex bytes.
std::optional<std::vector<std::uint8_t>> hex_of(std::string_view text) {
  std::vector<std::uint8_t> bytes;
  int high = -1;
  for (const char c : text) {
    if (c == ' ' || c == '\t' || c == ':' || c == ',' || c == '\r') {
      if (high >= 0) return std::nullopt;  // half a byte
      continue;
    }
    const char lower = static_cast<char>(c | 0x20);
    const int digit = c >= '0' && c <= '9'           ? c - '0'
                      : lower >= 'a' && lower <= 'f' ? lower - 'a' + 10
                                                     : -1;
    if (digit < 0) return std::nullopt;
    if (high < 0) {
      high = digit;
    } else {
      bytes.push_back(static_cast<std::uint8_t>(high << 4 | digit));
      high = -1;
    }
  }
  if (high >= 0 || bytes.empty()) return std::nullopt;
  return bytes;
}

// Whether text starts with the AT packets' lead, 41 54.
bool has_at_lead(std::string_view text) {
  const auto bytes = hex_of(text);
  return bytes && bytes->size() >= 2 && (*bytes)[0] == 'A' && (*bytes)[1] == 'T';
}

// A stream of the module's serial bytes: each frame decoded as it completes.
class AtCapture {
 public:
  AtCapture(const ModelChoice& models, Printer& printer) : models_(models), printer_(printer) {}

  void add(std::string_view text) {
    const auto bytes = hex_of(text);
    if (!bytes) {
      printer_.print_not_a_frame(
          error_object(nullptr, text, "not hex bytes of the USB-CAN module's AT packets"));
      return;
    }
    std::span<const std::uint8_t> rest(*bytes);
    while (!rest.empty()) {
      rest = rest.subspan(parser_.feed(rest));
      while (auto frame = parser_.next()) {
        rs::at::Packet packet{};
        const std::size_t n = rs::at::encode(*frame, packet);
        const std::string input = hex_bytes(packet.data(), n);
        Json out = decode_frame(*frame, input, models_);
        out["packet"] = input;
        printer_.print_frame(out);
        ++frames_;
      }
    }
  }

  // At the end: input that held no packet at all is not a capture.
  void finish() {
    if (frames_ == 0) {
      printer_.print_not_a_frame(
          error_object(nullptr, "", "no AT packet (41 54 ... 0D 0A) in the input"));
    }
  }

 private:
  const ModelChoice& models_;
  Printer& printer_;
  rs::at::PacketParser parser_;
  std::size_t frames_ = 0;
};

ModelChoice choose_models(const std::string& model, const std::string& config_path) {
  ModelChoice choice;
  if (!config_path.empty()) {
    const auto config = config::load_config_file(config_path);
    if (!config) throw VerbError(kExitConfig, config_path + ": " + config.error().what());
    for (const config::MotorConfig& motor : config->motors) {
      const auto ranges = rs::find_model(motor.model);
      if (ranges) choice.per_motor[static_cast<rs::MotorId>(motor.id)] = *ranges;
    }
  }
  if (!model.empty()) {
    const auto ranges = rs::find_model(model);
    if (!ranges)
      throw VerbError(kExitError,
                      "--model " + model + ": " + std::string(ranges.error().message()));
    choice.fallback = *ranges;
    choice.per_motor.clear();  // an explicit --model applies to every frame
  }
  return choice;
}

struct DecodeOptions {
  std::string model;
  std::vector<std::string> frames;
  bool at = false;
};

int run_decode(const CommonOptions& common, const DecodeOptions& options) {
  // Only a --config given reads a config: without one, frames decode as RS05.
  const ModelChoice models = choose_models(options.model, common.config_path);
  Printer printer(common.json);
  AtCapture capture(models, printer);
  const bool at = options.at || (!options.frames.empty() && has_at_lead(options.frames[0]));
  if (!options.frames.empty()) {
    for (const std::string& text : options.frames) {
      if (at) {
        capture.add(text);
      } else {
        decode_text(text, rs::parse_cansend, models, printer);
      }
    }
    if (at) capture.finish();
    return printer.exit_code();
  }
  std::string line;
  bool at_stream = options.at;
  bool first = true;
  while (std::getline(std::cin, line)) {
    if (first && line.find_first_not_of(" \t\r") != std::string::npos) {
      at_stream = at_stream || has_at_lead(line);
      first = false;
    }
    if (at_stream) {
      if (line.find_first_not_of(" \t\r") != std::string::npos) capture.add(line);
      continue;
    }
    const auto parsed = rs::parse_candump_line(line);
    if (!parsed && parsed.error().kind == rs::FrameTextErrorKind::empty) continue;
    decode_text(line, rs::parse_candump_line, models, printer);
  }
  if (at_stream) capture.finish();
  return printer.exit_code();
}

}  // namespace

void add_decode_verb(CLI::App& app, CommonOptions& common, const VerbSink& run) {
  auto options = std::make_shared<DecodeOptions>();
  CLI::App* verb = app.add_subcommand(
      "decode",
      "decode RobStride frames (ID#DATA arguments, or candump lines on stdin; or the USB-CAN "
      "module's AT packets as hex bytes)");
  verb->add_option("frames", options->frames, "frames as cansend ID#DATA (or AT packets' hex)");
  verb->add_option("--model", options->model,
                   "motor model for every frame (default: per motor from --config, else RS05)");
  verb->add_flag("--at", options->at,
                 "the input is hex bytes of the USB-CAN module's AT packets, one packet or a "
                 "capture (also recognised by the 41 54 lead)");
  verb->add_flag("--json", common.json, "one JSON object per line");
  verb->add_option("--config", common.config_path, "config file: the model of each motor ID");
  verb->callback([&common, options, run] {
    run([&common, options] { return run_decode(common, *options); });
  });
}

}  // namespace bytewrist::ctl
