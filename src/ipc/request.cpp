#include <cmath>
#include <cstdint>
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
    case Command::trajectory:
      return "trajectory";
    case Command::stop:
      return "stop";
    case Command::gains:
      return "gains";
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
  std::array<std::string_view, 3> fields;  // the arguments besides "cmd" and "id" ("" = none)
  std::size_t max_line = kMaxRequestLine;

  bool takes(std::string_view key) const {
    return !key.empty() && (key == fields[0] || key == fields[1] || key == fields[2]);
  }
};

constexpr CommandSpec kCommands[] = {
    {Command::status, "status", {}},
    {Command::set, "set", {"rpy", "ttl"}},
    {Command::enable, "enable", {}},
    {Command::disable, "disable", {}},
    {Command::stop, "stop", {}},
    {Command::clear_fault, "clear_fault", {}},
    {Command::subscribe, "subscribe", {"hz"}},
    {Command::trajectory, "trajectory", {"points", "t0"}, kMaxTrajectoryLine},
    {Command::gains, "gains", {"motor", "kp", "kd"}},
};

// nlohmann's messages start with "[json.exception.parse_error.101] "; the rest is the useful part.
std::string without_prefix(const char* what) {
  std::string text = what;
  const auto end = text.find("] ");
  return end == std::string::npos ? text : text.substr(end + 2);
}

// A first pass over a line that builds no tree: its top-level "cmd" (the last one, as the tree
// keeps it) and whether it holds more than `max_values` values. It stops at the first syntax error
// (the tree's parse reports that) and at the first value beyond the bound.
class RequestScan : public nlohmann::json_sax<json> {
 public:
  explicit RequestScan(std::size_t max_values) : max_values_(max_values) {}

  std::string cmd;
  bool too_many = false;

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t& text) override {
    if (depth_ == 1 && after_cmd_key_) cmd = text;
    return value();
  }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(); }
  bool start_array(std::size_t) override { return open(); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& name) override {
    const bool counted = value();
    after_cmd_key_ = depth_ == 1 && name == "cmd";
    return counted;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  bool value() {
    after_cmd_key_ = false;
    too_many = ++values_ > max_values_;
    return !too_many;
  }
  bool open() {
    const bool counted = value();
    ++depth_;
    return counted;
  }
  bool close() {
    --depth_;
    return true;
  }

  std::size_t max_values_;
  std::size_t values_ = 0;
  std::size_t depth_ = 0;
  bool after_cmd_key_ = false;
};

RequestScan scan(std::string_view line, std::size_t max_values) {
  RequestScan result(max_values);
  json::sax_parse(line.begin(), line.end(), &result);
  return result;
}

bool finite_number(const json& value) {
  return value.is_number() && std::isfinite(value.get<double>());
}

// rpy of set and of a trajectory's points: 3 finite numbers within kMaxSetpointMagnitude.
Expected<std::array<double, 3>, std::string> pose_of(const json* rpy, const std::string& what) {
  if (rpy == nullptr || !rpy->is_array() || rpy->size() != 3) {
    return unexpected(what + " must be an array of 3 numbers");
  }
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    const json& value = (*rpy)[i];
    if (!finite_number(value) || std::abs(value.get<double>()) > kMaxSetpointMagnitude) {
      return unexpected(what + "[" + std::to_string(i) + "] must be a finite number within +-" +
                        std::to_string(static_cast<int>(kMaxSetpointMagnitude)) + " rad");
    }
    out[i] = value.get<double>();
  }
  return out;
}

const json* field(const json& object, const char* key) {
  const auto found = object.find(key);
  return found == object.end() ? nullptr : &*found;
}

// gains: motor 1..3 and at least one of kp, kd, each a finite number.
Status<std::string> read_gains(const json& object, Request& request) {
  const json* motor = field(object, "motor");
  if (motor == nullptr || !motor->is_number_integer() || motor->get<std::int64_t>() < 1 ||
      motor->get<std::int64_t>() > 3) {
    return unexpected(std::string("gains: motor must be 1, 2 or 3 (as status numbers them)"));
  }
  request.motor = static_cast<int>(motor->get<std::int64_t>());
  for (const char* name : {"kp", "kd"}) {
    const json* gain = field(object, name);
    if (gain == nullptr) continue;
    if (!finite_number(*gain))
      return unexpected("gains: " + std::string(name) + " must be a finite number");
    (name[1] == 'p' ? request.kp : request.kd) = gain->get<double>();
  }
  if (!request.kp && !request.kd) return unexpected(std::string("gains: give kp, kd or both"));
  return Ok{};
}

Expected<std::vector<TimedPose>, std::string> points_of(const json* points) {
  if (points == nullptr || !points->is_array() || points->empty() ||
      points->size() > kMaxTrajectoryPoints) {
    return unexpected("trajectory: points must be an array of 1 to " +
                      std::to_string(kMaxTrajectoryPoints) + " points");
  }
  std::vector<TimedPose> out;
  out.reserve(points->size());
  for (std::size_t i = 0; i < points->size(); ++i) {
    const json& point = (*points)[i];
    const std::string at = "trajectory: points[" + std::to_string(i) + "]";
    if (!point.is_object()) return unexpected(at + " must be an object {\"t\":..,\"rpy\":[..]}");
    for (const auto& [key, value] : point.items()) {
      if (key != "t" && key != "rpy") return unexpected(at + ": unknown field \"" + key + "\"");
    }
    const json* t = field(point, "t");
    const bool in_order = t != nullptr && finite_number(*t) &&
                          (i == 0 ? t->get<double>() >= 0.0 : t->get<double>() > out.back().t) &&
                          t->get<double>() <= kMaxTrajectoryTime;
    if (!in_order) {
      return unexpected(at + ".t must be a finite number" +
                        (i == 0 ? std::string(" >= 0")
                                : " greater than points[" + std::to_string(i - 1) + "].t") +
                        ", at most 1e9");
    }
    auto rpy = pose_of(field(point, "rpy"), at + ".rpy");
    if (!rpy) return unexpected(rpy.error());
    out.push_back(TimedPose{t->get<double>(), *rpy});
  }
  return out;
}

}  // namespace

Expected<Request, RequestError> parse_request(std::string_view line) {
  if (line.size() > kMaxTrajectoryLine) {
    return error(RequestErrorKind::too_long,
                 "request longer than " + std::to_string(kMaxTrajectoryLine) + " bytes");
  }
  // Only a trajectory may be longer than kMaxRequestLine, and only that many values: checked
  // before the tree of the whole line is built.
  if (line.size() > kMaxRequestLine) {
    const RequestScan first = scan(line, kMaxTrajectoryValues);
    if (first.cmd != "trajectory") {
      return error(RequestErrorKind::too_long, "request longer than " +
                                                   std::to_string(kMaxRequestLine) +
                                                   " bytes (only a trajectory may be longer)");
    }
    if (first.too_many) {
      return error(RequestErrorKind::bad_field,
                   "trajectory: more than " + std::to_string(kMaxTrajectoryValues) +
                       " JSON values (" + std::to_string(kMaxTrajectoryPoints) +
                       " points hold 8 each)");
    }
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
  if (line.size() > spec->max_line) {
    return error(RequestErrorKind::too_long,
                 name + ": request longer than " + std::to_string(spec->max_line) + " bytes",
                 request.id);
  }
  for (const auto& [key, value] : object.items()) {
    if (key != "cmd" && key != "id" && !spec->takes(key)) {
      return error(RequestErrorKind::unknown_field, name + ": unknown field \"" + key + "\"",
                   request.id);
    }
  }

  if (spec->command == Command::set) {
    auto rpy = pose_of(field(object, "rpy"), "set: rpy");
    if (!rpy) return error(RequestErrorKind::bad_field, rpy.error(), request.id);
    request.rpy = *rpy;
    if (const json* ttl = field(object, "ttl")) {
      if (!finite_number(*ttl) || !(ttl->get<double>() > 0.0) ||
          ttl->get<double>() > kMaxSetpointTtl) {
        return error(RequestErrorKind::bad_field,
                     "set: ttl must be a number of seconds, more than 0 and at most " +
                         std::to_string(static_cast<int>(kMaxSetpointTtl)),
                     request.id);
      }
      request.ttl = ttl->get<double>();
    }
  } else if (spec->command == Command::subscribe) {
    const auto hz = object.find("hz");
    if (hz == object.end() || !finite_number(*hz) || hz->get<double>() < kMinSubscribeHz ||
        hz->get<double>() > kMaxSubscribeHz) {
      return error(RequestErrorKind::bad_field, "subscribe: hz must be a number in 1..1000",
                   request.id);
    }
    request.hz = hz->get<double>();
  } else if (spec->command == Command::trajectory) {
    if (const json* t0 = field(object, "t0")) {
      if (!finite_number(*t0) || t0->get<double>() < 0.0 ||
          t0->get<double>() > kMaxTrajectoryTime) {
        return error(RequestErrorKind::bad_field,
                     "trajectory: t0 must be a number of CLOCK_MONOTONIC seconds in [0, 1e9]",
                     request.id);
      }
      request.t0 = t0->get<double>();
    }
    auto points = points_of(field(object, "points"));
    if (!points) return error(RequestErrorKind::bad_field, points.error(), request.id);
    request.points = std::move(*points);
  } else if (spec->command == Command::gains) {
    if (auto gains = read_gains(object, request); !gains) {
      return error(RequestErrorKind::bad_field, gains.error(), request.id);
    }
  }
  return request;
}

bool names_trajectory_command(std::string_view head) {
  return scan(head, kMaxRequestLine).cmd == "trajectory";
}

}  // namespace bytewrist::ipc
