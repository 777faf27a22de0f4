#include "bytewrist/emu/fault_injection.hpp"

#include <charconv>
#include <cmath>
#include <initializer_list>
#include <vector>

namespace bytewrist::emu {
namespace {

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool parse_number(std::string_view text, double& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc{} && ptr == end && std::isfinite(out);
}

bool parse_motor(std::string_view text, int& motor, int& slot) {
  if (text == "all") {
    motor = -1;
    return true;
  }
  if (text.starts_with('#')) {  // the Nth drive of the config, from 1
    int n = 0;
    const char* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data() + 1, end, n);
    if (ec != std::errc{} || ptr != end || n < 1 || n > 128) return false;
    motor = -1;
    slot = n - 1;
    return true;
  }
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, motor);
  return ec == std::errc{} && ptr == end && motor >= 0 && motor <= 127;
}

bool parse_duration(std::string_view text, std::chrono::nanoseconds& out) {
  double scale = 1.0;
  std::string_view number = text;
  if (text.ends_with("us")) {
    scale = 1e3;
    number.remove_suffix(2);
  } else if (text.ends_with("ms")) {
    scale = 1e6;
    number.remove_suffix(2);
  } else if (text.ends_with("s")) {
    scale = 1e9;
    number.remove_suffix(1);
  } else {
    return false;  // a unit is required: "5" would be ambiguous
  }
  double value = 0;
  if (!parse_number(number, value) || value < 0 || value * scale > 60e9) return false;
  out = std::chrono::nanoseconds(static_cast<long long>(value * scale));
  return true;
}

bool parse_on_off(std::string_view text, bool& on) {
  if (text == "on")
    on = true;
  else if (text == "off")
    on = false;
  else
    return false;
  return true;
}

// Messages are joined piece by piece: gcc 12 at -O3 raises a false -Wrestrict on chains of
// std::string operator+.
std::string joined(std::initializer_list<std::string_view> pieces) {
  std::string message;
  for (std::string_view piece : pieces) message.append(piece);
  return message;
}

std::string usage(std::string_view verb) {
  if (verb == "blackout-after-zero") return "usage: blackout-after-zero on|off";
  if (verb == "silent") return "usage: silent ID [on|off]";
  if (verb == "jam") return "usage: jam ID [on|off]";
  if (verb == "late" || verb == "jitter") {
    return joined({"usage: ", verb, " ID DURATION (e.g. 5ms, 300us; at most 60s)"});
  }
  if (verb == "drop") return "usage: drop ID FRACTION (0..1)";
  if (verb == "fault") return "usage: fault ID over_temperature|over_current|under_voltage|encoder";
  if (verb == "position" || verb == "temperature") return joined({"usage: ", verb, " ID VALUE"});
  if (verb == "protocol") return "usage: protocol ID private|mit";
  if (verb == "reset") return "usage: reset ID";
  if (verb == "power_cycle") return "usage: power_cycle ID";
  return "usage: clear ID";
}

}  // namespace

std::string InjectionError::message() const {
  switch (code) {
    case InjectionErrc::kEmpty:
      return "empty injection";
    case InjectionErrc::kUnknownVerb:
      return joined({"unknown injection '", verb, "'"});
    case InjectionErrc::kBadMotor:
      return joined({"'", verb, "' needs a motor ID 0..127, 'all' or '#N'"});
    case InjectionErrc::kBadArguments:
      return usage(verb);
    case InjectionErrc::kUnknownFault:
      return joined(
          {"unknown fault '", arg, "' (over_temperature, over_current, under_voltage, encoder)"});
    case InjectionErrc::kNoSuchMotor:
      return joined({"no emulated motor ", std::to_string(motor)});
  }
  return "bad injection";
}

Expected<Injection, InjectionError> parse_injection(std::string_view line) {
  const auto words = split_words(line);
  if (words.empty()) return unexpected(InjectionError{.code = InjectionErrc::kEmpty});
  const std::string_view verb = words[0];
  const auto fail = [verb](InjectionErrc code, std::string_view arg = {}) {
    return unexpected(
        InjectionError{.code = code, .verb = std::string(verb), .arg = std::string(arg)});
  };
  const auto bad_arguments = [&fail] { return fail(InjectionErrc::kBadArguments); };
  Injection injection;

  if (verb == "blackout-after-zero") {
    injection.kind = Injection::Kind::blackout_after_zero;
    if (words.size() != 2 || !parse_on_off(words[1], injection.on)) {
      return bad_arguments();
    }
    return injection;
  }
  if (words.size() < 2 || !parse_motor(words[1], injection.motor, injection.slot)) {
    return fail(InjectionErrc::kBadMotor);
  }
  const std::string_view arg = words.size() > 2 ? words[2] : std::string_view{};
  const bool one_arg = words.size() == 3;

  if (verb == "silent" || verb == "jam") {
    injection.kind = verb == "silent" ? Injection::Kind::silent : Injection::Kind::jam;
    if (words.size() > 3 || (words.size() == 3 && !parse_on_off(arg, injection.on))) {
      return bad_arguments();
    }
  } else if (verb == "late" || verb == "jitter") {
    injection.kind = verb == "late" ? Injection::Kind::late : Injection::Kind::jitter;
    if (!one_arg || !parse_duration(arg, injection.duration)) {
      return bad_arguments();
    }
  } else if (verb == "drop") {
    injection.kind = Injection::Kind::drop;
    if (!one_arg || !parse_number(arg, injection.value) || injection.value < 0 ||
        injection.value > 1) {
      return bad_arguments();
    }
  } else if (verb == "fault") {
    injection.kind = Injection::Kind::fault;
    if (!one_arg) return bad_arguments();
    if (arg == "over_temperature")
      injection.fault = InjectedFault::over_temperature;
    else if (arg == "over_current")
      injection.fault = InjectedFault::over_current;
    else if (arg == "under_voltage")
      injection.fault = InjectedFault::under_voltage;
    else if (arg == "encoder")
      injection.fault = InjectedFault::encoder;
    else
      return fail(InjectionErrc::kUnknownFault, arg);
  } else if (verb == "reset") {
    injection.kind = Injection::Kind::reset;
    if (words.size() != 2) return bad_arguments();
  } else if (verb == "position" || verb == "temperature") {
    injection.kind = verb == "position" ? Injection::Kind::position : Injection::Kind::temperature;
    if (!one_arg || !parse_number(arg, injection.value)) {
      return bad_arguments();
    }
  } else if (verb == "protocol") {
    injection.kind = Injection::Kind::protocol_mit;
    if (!one_arg || (arg != "mit" && arg != "private")) return bad_arguments();
    injection.on = arg == "mit";
  } else if (verb == "power_cycle") {
    injection.kind = Injection::Kind::power_cycle;
    if (words.size() != 2) return bad_arguments();
  } else if (verb == "clear") {
    injection.kind = Injection::Kind::clear;
    if (words.size() != 2) return bad_arguments();
  } else {
    return fail(InjectionErrc::kUnknownVerb);
  }
  return injection;
}

}  // namespace bytewrist::emu
