// Typed, strict reading of YAML nodes for the config loader: every value is checked for its type,
// finiteness and key path, and every map for unknown and duplicate keys.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "bytewrist/config/loader.hpp"
#include "bytewrist/config/schema.hpp"

namespace bytewrist::config::detail {

// Thrown inside the loader only and turned into Expected's error at parse_config(): the reading
// code stays linear instead of checking a result after each of its ~50 keys.
struct ConfigFailure {
  ConfigError error;
};

[[noreturn]] void fail(std::string key, std::string message);

// Scalar conversions; `key` names the value in errors.
double read_double(const YAML::Node& node, const std::string& key);
int read_int(const YAML::Node& node, const std::string& key);
unsigned read_octal(const YAML::Node& node, const std::string& key);
bool read_bool(const YAML::Node& node, const std::string& key);
std::string read_string(const YAML::Node& node, const std::string& key);

// The same by the type of `out`, as the schema's keys are typed (an unsigned is an octal mode).
void read_value(const YAML::Node& node, const std::string& key, double& out);
void read_value(const YAML::Node& node, const std::string& key, int& out);
void read_value(const YAML::Node& node, const std::string& key, unsigned& out);
void read_value(const YAML::Node& node, const std::string& key, bool& out);
void read_value(const YAML::Node& node, const std::string& key, std::string& out);
void read_value(const YAML::Node& node, const std::string& key, schema::Matrix3& out);

// One YAML map with a fixed set of allowed keys. Construction rejects a non-map, unknown keys and
// duplicate keys; read() leaves `out` untouched when the key is absent.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, const std::vector<std::string>& keys);

  bool has(const std::string& key) const;
  YAML::Node child(const std::string& key) const;
  std::string path_of(const std::string& key) const;

  template <class T>
  void read(const std::string& key, T& out) const {
    if (has(key)) read_value(node_[key], path_of(key), out);
  }

 private:
  YAML::Node node_;
  std::string path_;
};

}  // namespace bytewrist::config::detail
