// YAML -> Config: the structural half of loading (keys, types, shapes), each key as the schema
// declares it. The value rules live in validation.cpp so that a Config built in code can be
// checked the same way.
#include "bytewrist/config/loader.hpp"

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>
#include <utility>
#include <variant>
#include <vector>

#include "bytewrist/config/schema.hpp"

#include "yaml_reader.hpp"

namespace bytewrist::config {
namespace {

using detail::fail;
using detail::MapReader;
using schema::AnyKey;

// The map a key lives in ("" = the top level) and its name in that map.
std::pair<std::string, std::string> split_path(const std::string& path) {
  const auto dot = path.find('.');
  if (dot == std::string::npos) return {"", path};
  return {path.substr(0, dot), path.substr(dot + 1)};
}

// The names `map_name` may hold: its keys' names, and for the top level also every section.
std::vector<std::string> names_in(const std::string& map_name) {
  std::vector<std::string> names;
  if (map_name.empty()) names.push_back(schema::kMotorsKey);
  for (const AnyKey<Config>& key : schema::schema().keys) {
    const auto [map, name] = split_path(schema::path_of(key));
    std::string entry;
    if (map_name.empty()) {
      entry = map.empty() ? name : map;  // a top-level key or a section
    } else if (map == map_name) {
      entry = name;
    } else {
      continue;
    }
    if (std::find(names.begin(), names.end(), entry) == names.end()) names.push_back(entry);
  }
  return names;
}

template <class Owner>
void read_key(const MapReader& map, const std::string& name, const AnyKey<Owner>& any,
              Owner& owner) {
  std::visit(
      [&](const auto& key) {
        if (key.required && !map.has(name)) fail(map.path_of(name), "is required");
        map.read(name, key.ref(owner));
      },
      any);
}

void read_motors(const YAML::Node& node, std::array<MotorConfig, 3>& motors) {
  const std::string list = schema::kMotorsKey;
  if (!node) fail(list, "is required: one entry per stage, exactly 3 (fail closed)");
  if (!node.IsSequence()) fail(list, "must be a list of 3 motors");
  if (node.size() != motors.size()) {
    fail(list, "must list exactly 3 motors, got " + std::to_string(node.size()));
  }
  const auto& keys = schema::schema().motor_keys;
  std::vector<std::string> names;
  for (const auto& key : keys) names.push_back(schema::path_of(key));
  for (std::size_t i = 0; i < motors.size(); ++i) {
    const MapReader map(node[i], list + "[" + std::to_string(i) + "]", names);
    for (std::size_t k = 0; k < keys.size(); ++k) read_key(map, names[k], keys[k], motors[i]);
  }
}

Config read_config(const YAML::Node& root) {
  Config config;
  if (!root || root.IsNull()) fail("", "the configuration is empty (motors are required)");
  const MapReader top(root, "", names_in(""));
  read_motors(top.child(schema::kMotorsKey), config.motors);
  // A section's map is checked for unknown and duplicate keys when the first of its keys is read
  // (the schema lists a section's keys together).
  std::string section;
  std::optional<MapReader> map;
  for (const AnyKey<Config>& any : schema::schema().keys) {
    const auto [map_name, name] = split_path(schema::path_of(any));
    if (map_name.empty()) {
      read_key(top, name, any, config);
      continue;
    }
    if (!top.has(map_name)) continue;
    if (map_name != section) {
      section = map_name;
      map.emplace(top.child(map_name), map_name, names_in(map_name));
    }
    read_key(*map, name, any, config);
  }
  return config;
}

}  // namespace

Expected<Config, ConfigError> parse_config(const std::string& yaml_text) {
  Config config;
  try {
    config = read_config(YAML::Load(yaml_text));
  } catch (const detail::ConfigFailure& failure) {
    return unexpected(failure.error);
  } catch (const YAML::Exception& e) {
    // e.mark.line is 0-based; people count from 1.
    return unexpected(ConfigError{"", "YAML syntax error at line " +
                                          std::to_string(e.mark.line + 1) + ", column " +
                                          std::to_string(e.mark.column + 1) + ": " + e.msg});
  }
  const Status<ConfigError> valid = validate_config(config);
  if (!valid) return unexpected(valid.error());
  return config;
}

Expected<Config, ConfigError> load_config_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) return unexpected(ConfigError{"", "cannot read " + path});
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) return unexpected(ConfigError{"", "cannot read " + path});
  return parse_config(text.str());
}

}  // namespace bytewrist::config
