// The configuration schema: every key of config/bytewrist.yaml declared once, as its YAML path, the
// Config member it fills (whose initializer in config.hpp is the key's default), the rules its
// value must satisfy with their messages, and a line of documentation. The loader reads the keys
// from it, validate_config() checks their rules from it, and the tests hold the shipped file and
// the README's table to it. Rules that relate several keys are named checks in the validation.
// Free of the YAML library: it describes values, the loader reads them.
#pragma once

#include <array>
#include <string>
#include <variant>
#include <vector>

#include "bytewrist/config/config.hpp"

namespace bytewrist::config::schema {

using Matrix3 = std::array<std::array<double, 3>, 3>;

// How a broken rule's message shows the value: ", got 10", ", got \"loud\"", or not at all.
enum class Shown { value, quoted, nothing };

template <class T>
struct Rule {
  bool (*holds)(const T& value);  // for a number also required to be finite
  std::string message;            // what the value must be, e.g. "must be in [50, 2000] Hz"
  Shown shown = Shown::value;
};

// One key of type T inside an Owner (Config, or MotorConfig for each entry of `motors`). The value
// types and their YAML forms: double a number, int an integer (decimal, 0x or 0o), unsigned a file
// mode in octal, bool true/false, std::string any scalar, Matrix3 a list of 3 rows of 3 numbers.
template <class Owner, class T>
struct Key {
  std::string path;  // "loop.rate_hz"; for a motor key the part after "motors[i].", e.g. "kp"
  T& (*ref)(Owner& owner);
  const T& (*get)(const Owner& owner);
  std::vector<Rule<T>> rules;
  std::string doc;
  bool required = false;  // no default: the file must give it
};

template <class Owner>
using AnyKey = std::variant<Key<Owner, double>, Key<Owner, int>, Key<Owner, unsigned>,
                            Key<Owner, bool>, Key<Owner, std::string>, Key<Owner, Matrix3>>;

template <class Owner>
const std::string& path_of(const AnyKey<Owner>& key) {
  return std::visit([](const auto& k) -> const std::string& { return k.path; }, key);
}

// `motors` is the one list: required, exactly Config::motors.size() entries, each a map of the
// motor keys.
inline constexpr const char* kMotorsKey = "motors";

struct Schema {
  std::vector<AnyKey<Config>> keys;  // in the order they are read and checked
  std::vector<AnyKey<MotorConfig>> motor_keys;
};

const Schema& schema();

// A value as an error message shows it: numbers without trailing zeros ("0.96", "500"), a mode in
// octal ("0660"), a matrix as YAML flow lists.
std::string value_text(double value);
std::string value_text(int value);
std::string value_text(unsigned mode);
std::string value_text(bool value);
std::string value_text(const std::string& value);
std::string value_text(const Matrix3& matrix);

}  // namespace bytewrist::config::schema
