#include "bytewrist/config/gains_writer.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <vector>

#include "bytewrist/config/loader.hpp"

namespace bytewrist::config {

namespace {

struct Span {
  std::size_t begin = 0, end = 0;
  std::string text;
};

// Shortest text that reads back as the same double, with a decimal point as the shipped file has.
std::string number_text(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string text(buffer, ec == std::errc{} ? end : buffer);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

// Where the plain scalar starting at `begin` ends: a flow separator, a comment or the line's end.
std::size_t scalar_end(const std::string& text, std::size_t begin) {
  std::size_t end = begin;
  while (end < text.size() && std::string_view(",]}#\r\n").find(text[end]) == std::string::npos) {
    ++end;
  }
  while (end > begin && (text[end - 1] == ' ' || text[end - 1] == '\t')) --end;
  return end;
}

}  // namespace

Expected<std::string, GainsWriteError> write_gains(const std::string& yaml_text,
                                                   const std::array<Gains, 3>& gains) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return unexpected(GainsWriteError{"", std::string("not YAML: ") + e.what()});
  }
  const YAML::Node motors = root["motors"];
  if (!motors.IsSequence() || motors.size() != gains.size()) {
    return unexpected(GainsWriteError{"motors", "must be a list of 3 motors"});
  }
  std::vector<Span> spans;
  for (std::size_t i = 0; i < gains.size(); ++i) {
    for (const char* name : {"kp", "kd"}) {
      const std::string key = "motors[" + std::to_string(i) + "]." + name;
      const YAML::Node motor = motors[i];
      const YAML::Node value = motor.IsMap() ? motor[name] : YAML::Node();
      if (!value.IsDefined() || !value.IsScalar() || value.Mark().pos < 0) {
        return unexpected(GainsWriteError{key, "not found: the file must give it as a number"});
      }
      const auto begin = static_cast<std::size_t>(value.Mark().pos);
      const double gain = name[1] == 'p' ? gains[i].kp : gains[i].kd;
      spans.push_back({begin, scalar_end(yaml_text, begin), number_text(gain)});
    }
  }
  // From the end, so that each replacement leaves the positions before it where they were.
  std::sort(spans.begin(), spans.end(),
            [](const Span& a, const Span& b) { return a.begin > b.begin; });
  std::string out = yaml_text;
  for (const Span& span : spans) out.replace(span.begin, span.end - span.begin, span.text);

  const auto reread = parse_config(out);
  if (!reread) return unexpected(GainsWriteError{reread.error().key, reread.error().message});
  for (std::size_t i = 0; i < gains.size(); ++i) {
    if (reread->motors[i].kp != gains[i].kp || reread->motors[i].kd != gains[i].kd) {
      return unexpected(GainsWriteError{"motors[" + std::to_string(i) + "]",
                                        "the rewritten file does not read back as these gains"});
    }
  }
  return out;
}

}  // namespace bytewrist::config
