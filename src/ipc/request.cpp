#include <cmath>
#include <nlohmann/json.hpp>

#include "bytewrist/ipc/request.hpp"

namespace bytewrist::ipc {

std::string_view to_string(Command command) {
  switch (command) {
    case Command::status:
      return "status";
    case Command::set:
      return "set";
    case Command::enable:
      return "enable";
    case Command::disable:
      return "disable";
    case Command::clear_fault:
      return "clear_fault";
    case Command::subscribe:
      return "subscribe";
  }
  return "unknown";
}

std::string_view to_string(RequestErrorKind kind) {
  switch (kind) {
    case RequestErrorKind::too_long:
      return "too_long";
    case RequestErrorKind::malformed_json:
      return "malformed_json";
    case RequestErrorKind::number_overflow:
      return "number_overflow";
    case RequestErrorKind::not_an_object:
      return "not_an_object";
    case RequestErrorKind::bad_command:
      return "bad_command";
    case RequestErrorKind::unknown_command:
      return "unknown_command";
    case RequestErrorKind::unknown_field:
      return "unknown_field";
    case RequestErrorKind::bad_field:
      return "bad_field";
  }
  return "unknown";
}

namespace {

using json = nlohmann::json;

Unexpected<RequestError> error(RequestErrorKind kind, std::string message, std::string id = {}) {
  return unexpected(RequestError{kind, std::move(message), std::move(id)});
}

struct CommandSpec {
  Command command;
  std::string_view name;
  std::string_view field;  // the one argument it takes besides "cmd" and "id" ("" = none)
};

constexpr CommandSpec kCommands[] = {
    {Command::status, "status", ""},           {Command::set, "set", "rpy"},
    {Command::enable, "enable", ""},           {Command::disable, "disable", ""},
    {Command::clear_fault, "clear_fault", ""}, {Command::subscribe, "subscribe", "hz"},
};

// nlohmann's messages start with "[json.exception.parse_error.101] "; the rest is the useful part.
std::string without_prefix(const char* what) {
  std::string text = what;
  const auto end = text.find("] ");
  return end == std::string::npos ? text : text.substr(end + 2);
}

bool finite_number(const json& value) {
  return value.is_number() && std::isfinite(value.get<double>());
}

}  // namespace

Expected<Request, RequestError> parse_request(std::string_view line) {
  if (line.size() > kMaxRequestLine) {
    return error(RequestErrorKind::too_long,
                 "request longer than " + std::to_string(kMaxRequestLine) + " bytes");
  }
  json object;
  try {
    object = json::parse(line);
  } catch (const json::out_of_range& e) {
    return error(RequestErrorKind::number_overflow, without_prefix(e.what()));
  } catch (const json::exception& e) {
    return error(RequestErrorKind::malformed_json, "malformed JSON: " + without_prefix(e.what()));
  }
  if (!object.is_object()) {
    return error(RequestErrorKind::not_an_object,
                 std::string("a request is a JSON object, got ") + object.type_name());
  }

  Request request;
  if (const auto id = object.find("id"); id != object.end()) {
    if (!id->is_string() && !id->is_number_integer()) {
      return error(RequestErrorKind::bad_field, "id must be a string or an integer");
    }
    request.id = id->dump();
  }
  const auto cmd = object.find("cmd");
  if (cmd == object.end() || !cmd->is_string()) {
    return error(RequestErrorKind::bad_command, "a request needs \"cmd\", a string", request.id);
  }
  const std::string name = cmd->get<std::string>();
  const CommandSpec* spec = nullptr;
  for (const CommandSpec& candidate : kCommands) {
    if (candidate.name == name) spec = &candidate;
  }
  if (spec == nullptr) {
    return error(RequestErrorKind::unknown_command, "unknown cmd \"" + name + "\"", request.id);
  }
  request.command = spec->command;
  for (const auto& [key, value] : object.items()) {
    if (key != "cmd" && key != "id" && key != spec->field) {
      return error(RequestErrorKind::unknown_field, name + ": unknown field \"" + key + "\"",
                   request.id);
    }
  }

  if (spec->command == Command::set) {
    const auto rpy = object.find("rpy");
    if (rpy == object.end() || !rpy->is_array() || rpy->size() != 3) {
      return error(RequestErrorKind::bad_field, "set: rpy must be an array of 3 numbers",
                   request.id);
    }
    for (std::size_t i = 0; i < 3; ++i) {
      const json& value = (*rpy)[i];
      if (!finite_number(value) || std::abs(value.get<double>()) > kMaxSetpointMagnitude) {
        return error(RequestErrorKind::bad_field,
                     "set: rpy[" + std::to_string(i) + "] must be a finite number within +-" +
                         std::to_string(static_cast<int>(kMaxSetpointMagnitude)) + " rad",
                     request.id);
      }
      request.rpy[i] = value.get<double>();
    }
  } else if (spec->command == Command::subscribe) {
    const auto hz = object.find("hz");
    if (hz == object.end() || !finite_number(*hz) || hz->get<double>() < kMinSubscribeHz ||
        hz->get<double>() > kMaxSubscribeHz) {
      return error(RequestErrorKind::bad_field, "subscribe: hz must be a number in 1..1000",
                   request.id);
    }
    request.hz = hz->get<double>();
  }
  return request;
}

}  // namespace bytewrist::ipc
