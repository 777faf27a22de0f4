// Typed, strict reading of YAML nodes for the config loader: every value is checked for its type,
// finiteness and key path, and every map for unknown and duplicate keys.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "bytewrist/config/loader.hpp"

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

// One YAML map with a fixed set of allowed keys. Construction rejects a non-map, unknown keys and
// duplicate keys; the read_* methods leave `out` untouched when the key is absent.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, std::initializer_list<const char*> keys);

  bool has(const char* key) const;
  YAML::Node child(const char* key) const;
  std::string path_of(const char* key) const;

  void read(const char* key, double& out) const;
  void read(const char* key, int& out) const;
  void read(const char* key, bool& out) const;
  void read(const char* key, std::string& out) const;
  void read_octal(const char* key, unsigned& out) const;

 private:
  YAML::Node node_;
  std::string path_;
};

}  // namespace bytewrist::config::detail
