#include "yaml_reader.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>

namespace bytewrist::config::detail {

void fail(std::string key, std::string message) {
  throw ConfigFailure{ConfigError{std::move(key), std::move(message)}};
}

namespace {

const char* type_name(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? "a quoted string" : "a scalar";
    default:
      return "nothing";
  }
}

// A number must be a plain (unquoted) scalar: `kp: "20"` is a string, not a gain.
const std::string& plain_scalar(const YAML::Node& node, const std::string& key, const char* want) {
  if (!node.IsScalar() || node.Tag() == "!") {
    fail(key, std::string("must be ") + want + ", got " + type_name(node));
  }
  return node.Scalar();
}

// Integer text: optional sign, then decimal, 0x hexadecimal or 0o octal digits; nothing else.
bool parse_integer(const std::string& text, int default_base, long long& out) {
  std::string body = text;
  bool negative = false;
  if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
    negative = body[0] == '-';
    body.erase(0, 1);
  }
  int base = default_base;
  if (body.size() > 2 && body[0] == '0' && (body[1] == 'x' || body[1] == 'X')) {
    base = 16;
    body.erase(0, 2);
  } else if (body.size() > 2 && body[0] == '0' && (body[1] == 'o' || body[1] == 'O')) {
    base = 8;
    body.erase(0, 2);
  }
  if (body.empty()) return false;
  for (char c : body) {
    const bool digit = base == 16 ? std::isxdigit(static_cast<unsigned char>(c)) != 0
                                  : (c >= '0' && c < static_cast<char>('0' + base));
    if (!digit) return false;
  }
  errno = 0;
  const long long value = std::strtoll(body.c_str(), nullptr, base);
  if (errno == ERANGE) return false;
  out = negative ? -value : value;
  return true;
}

}  // namespace

double read_double(const YAML::Node& node, const std::string& key) {
  const std::string& text = plain_scalar(node, key, "a number");
  static const std::set<std::string> yaml_non_finite = {".inf",  ".Inf",  ".INF",  "+.inf",
                                                        "+.Inf", "+.INF", "-.inf", "-.Inf",
                                                        "-.INF", ".nan",  ".NaN",  ".NAN"};
  if (yaml_non_finite.count(text) != 0) fail(key, "must be a finite number, got " + text);
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    fail(key, "must be a number, got \"" + text + "\"");
  }
  // strtod accepts "inf", "nan" and overflows such as 1e400 to inf; underflow to 0 is harmless.
  if (!std::isfinite(value)) fail(key, "must be a finite number, got " + text);
  return value;
}

int read_int(const YAML::Node& node, const std::string& key) {
  const std::string& text = plain_scalar(node, key, "an integer");
  long long value = 0;
  if (!parse_integer(text, 10, value)) fail(key, "must be an integer, got \"" + text + "\"");
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    fail(key, "integer " + text + " is out of range");
  }
  return static_cast<int>(value);
}

unsigned read_octal(const YAML::Node& node, const std::string& key) {
  const std::string& text = plain_scalar(node, key, "an octal file mode");
  long long value = 0;
  if (text.empty() || text[0] == '-' || text[0] == '+' || !parse_integer(text, 8, value) ||
      value > 07777) {
    fail(key, "must be an octal file mode such as 0660, got \"" + text + "\"");
  }
  return static_cast<unsigned>(value);
}

bool read_bool(const YAML::Node& node, const std::string& key) {
  const std::string& text = plain_scalar(node, key, "true or false");
  if (text == "true" || text == "True" || text == "TRUE") return true;
  if (text == "false" || text == "False" || text == "FALSE") return false;
  fail(key, "must be true or false, got \"" + text + "\"");
}

std::string read_string(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail(key, std::string("must be a string, got ") + type_name(node));
  return node.Scalar();
}

void read_value(const YAML::Node& node, const std::string& key, double& out) {
  out = read_double(node, key);
}
void read_value(const YAML::Node& node, const std::string& key, int& out) {
  out = read_int(node, key);
}
void read_value(const YAML::Node& node, const std::string& key, unsigned& out) {
  out = read_octal(node, key);
}
void read_value(const YAML::Node& node, const std::string& key, bool& out) {
  out = read_bool(node, key);
}
void read_value(const YAML::Node& node, const std::string& key, std::string& out) {
  out = read_string(node, key);
}
void read_value(const YAML::Node& node, const std::string& key, schema::Matrix3& out) {
  if (!node.IsSequence() || node.size() != out.size()) fail(key, "must be a list of 3 rows");
  for (std::size_t r = 0; r < out.size(); ++r) {
    const std::string row_key = key + "[" + std::to_string(r) + "]";
    const YAML::Node row = node[r];
    if (!row.IsSequence() || row.size() != out[r].size()) {
      fail(row_key, "must be a list of 3 numbers");
    }
    for (std::size_t c = 0; c < out[r].size(); ++c) {
      out[r][c] = read_double(row[c], row_key + "[" + std::to_string(c) + "]");
    }
  }
}

MapReader::MapReader(const YAML::Node& node, std::string path, const std::vector<std::string>& keys)
    : node_(node), path_(std::move(path)) {
  if (!node.IsMap()) {
    fail(path_, std::string("must be a map, got ") + type_name(node));
  }
  std::set<std::string> seen;
  for (const auto& entry : node) {
    if (!entry.first.IsScalar()) fail(path_, "has a key that is not a string");
    const std::string name = entry.first.Scalar();
    bool known = false;
    for (const std::string& allowed : keys) known = known || name == allowed;
    if (!known) fail(path_of(name), "unknown key");
    if (!seen.insert(name).second) fail(path_of(name), "duplicate key");
  }
}

bool MapReader::has(const std::string& key) const {
  return static_cast<bool>(node_[key]);
}

YAML::Node MapReader::child(const std::string& key) const {
  return node_[key];
}

std::string MapReader::path_of(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

}  // namespace bytewrist::config::detail
