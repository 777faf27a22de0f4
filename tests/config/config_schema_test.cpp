// The shipped config/bytewrist.yaml and the README's configuration table name exactly the keys of
// the loader's schema, with the defaults of Config: none of the three can drift from the others.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bytewrist/config/loader.hpp"
#include "bytewrist/config/schema.hpp"
#include "yaml_reader.hpp"

namespace bytewrist::config {
namespace {

using schema::AnyKey;

const std::string kShippedPath = BYTEWRIST_SOURCE_DIR "/config/bytewrist.yaml";
const std::string kReadmePath = BYTEWRIST_SOURCE_DIR "/README.md";
const std::string kMotorPrefix = std::string(schema::kMotorsKey) + "[i].";

std::string text_of(const std::string& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  EXPECT_TRUE(file.good() || file.eof()) << "cannot read " << path;
  return text.str();
}

// Every key the schema declares, as the README names it: "loop.rate_hz", "motors",
// "motors[i].kp".
std::set<std::string> schema_keys() {
  std::set<std::string> keys = {schema::kMotorsKey};
  for (const auto& key : schema::schema().keys) keys.insert(schema::path_of(key));
  for (const auto& key : schema::schema().motor_keys) {
    keys.insert(kMotorPrefix + schema::path_of(key));
  }
  return keys;
}

// Whether `node`, read as `key`'s value, equals that key's value in `expected`.
template <class Owner>
testing::AssertionResult reads_as(const AnyKey<Owner>& any, const YAML::Node& node,
                                  const Owner& expected) {
  return std::visit(
      [&](const auto& key) {
        Owner read;
        try {
          detail::read_value(node, key.path, key.ref(read));
        } catch (const detail::ConfigFailure& failure) {
          return testing::AssertionFailure() << failure.error.what();
        }
        if (key.get(read) == key.get(expected)) return testing::AssertionSuccess();
        return testing::AssertionFailure() << schema::value_text(key.get(read)) << " instead of "
                                           << schema::value_text(key.get(expected));
      },
      any);
}

testing::AssertionResult text_reads_as(const auto& key, const std::string& text,
                                       const auto& expected) {
  try {
    return reads_as(key, YAML::Load(text), expected);
  } catch (const YAML::Exception& e) {
    return testing::AssertionFailure() << "\"" << text << "\" is no YAML value: " << e.what();
  }
}

// The value at a schema path ("loop.rate_hz", "log_level") of the shipped file.
YAML::Node shipped_value(const YAML::Node& shipped, const std::string& path) {
  const auto dot = path.find('.');
  if (dot == std::string::npos) return shipped[path];
  return shipped[path.substr(0, dot)][path.substr(dot + 1)];
}

// The key paths a YAML document gives, a motor key ("motors[i].kp") once for each motor.
std::multiset<std::string> paths_in(const YAML::Node& document) {
  std::multiset<std::string> paths;
  for (const auto& entry : document) {
    const std::string name = entry.first.Scalar();
    if (name == schema::kMotorsKey) {
      paths.insert(name);
      for (const auto& motor : entry.second) {
        for (const auto& field : motor) paths.insert(kMotorPrefix + field.first.Scalar());
      }
    } else if (entry.second.IsMap()) {
      for (const auto& field : entry.second) paths.insert(name + "." + field.first.Scalar());
    } else {
      paths.insert(name);
    }
  }
  return paths;
}

struct ReadmeRow {
  std::string key;      // without its backticks
  std::string shipped;  // cells as written, without backticks
  std::string omitted;
};

std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line.substr(1));
  for (std::string cell; std::getline(stream, cell, '|');) {
    const auto first = cell.find_first_not_of(' ');
    const auto last = cell.find_last_not_of(' ');
    cell = first == std::string::npos ? "" : cell.substr(first, last - first + 1);
    if (cell.size() >= 2 && cell.front() == '`' && cell.back() == '`') {
      cell = cell.substr(1, cell.size() - 2);
    }
    cells.push_back(cell);
  }
  return cells;
}

// The table under "## Configuration reference", its columns found by their headings.
std::vector<ReadmeRow> readme_table() {
  std::stringstream readme(text_of(kReadmePath));
  std::string line;
  while (std::getline(readme, line) && line != "## Configuration reference") {
  }
  while (std::getline(readme, line) && line.rfind("| key |", 0) != 0) {
  }
  const std::vector<std::string> headings = cells_of(line);
  const auto column = [&](const std::string& heading) {
    const auto at = std::find(headings.begin(), headings.end(), heading);
    EXPECT_NE(at, headings.end()) << "README configuration table: no column \"" << heading << "\"";
    return static_cast<std::size_t>(at - headings.begin());
  };
  const std::size_t key = column("key"), shipped = column("shipped"),
                    omitted = column("if omitted");
  std::vector<ReadmeRow> rows;
  while (std::getline(readme, line) && line.rfind("|", 0) == 0) {
    if (line.rfind("|---", 0) == 0) continue;
    const std::vector<std::string> cells = cells_of(line);
    if (cells.size() != headings.size()) {
      ADD_FAILURE() << "README configuration table: row of " << cells.size() << " cells under "
                    << headings.size() << " headings: " << line;
      continue;
    }
    rows.push_back({cells[key], cells[shipped], cells[omitted]});
  }
  return rows;
}

std::map<std::string, ReadmeRow> readme_rows_by_key() {
  std::map<std::string, ReadmeRow> rows;
  for (const ReadmeRow& row : readme_table()) rows.emplace(row.key, row);
  return rows;
}

// A motor row's shipped cell: one value for all motors, or one per motor ("1, 2, 3").
std::vector<std::string> per_motor(const std::string& cell, std::size_t motors) {
  std::vector<std::string> values;
  std::stringstream stream(cell);
  for (std::string value; std::getline(stream, value, ',');) {
    values.push_back(value.substr(value.find_first_not_of(' ')));
  }
  if (values.size() != motors) values.assign(motors, cell);
  return values;
}

constexpr const char* kRequired = "**required**";

TEST(ConfigSchema, ShippedFileNamesEverySchemaKeyAndNoOther) {
  const std::multiset<std::string> given = paths_in(YAML::LoadFile(kShippedPath));
  const std::set<std::string> declared = schema_keys();
  const std::size_t motors = Config{}.motors.size();
  for (const std::string& key : declared) {
    const std::size_t times = key.rfind(kMotorPrefix, 0) == 0 ? motors : 1;
    EXPECT_EQ(given.count(key), times)
        << "config/bytewrist.yaml does not give " << key << " " << times << " time(s)";
  }
  for (const std::string& path : given) {
    EXPECT_EQ(declared.count(path), 1u)
        << "config/bytewrist.yaml gives " << path << ", which the schema does not declare";
  }
}

// The repository's file is for vcan and the emulator; omitted, these name the robot's bus, where
// no other program's frame is a drive's word (the installed example says the same).
const std::set<std::string> kShippedForTheEmulator = {"can.interface", "can.local_frames"};

TEST(ConfigSchema, ShippedFileGivesEachKeyOutsideTheMotorsItsDefault) {
  const YAML::Node shipped = YAML::LoadFile(kShippedPath);
  const Config defaults;
  for (const auto& key : schema::schema().keys) {
    const std::string& path = schema::path_of(key);
    const YAML::Node value = shipped_value(shipped, path);
    if (!value) continue;  // a missing key is the test above's failure
    if (kShippedForTheEmulator.contains(path)) {
      EXPECT_FALSE(reads_as(key, value, defaults)) << "config/bytewrist.yaml, " << path;
      continue;
    }
    EXPECT_TRUE(reads_as(key, value, defaults)) << "config/bytewrist.yaml, " << path;
  }
}

TEST(ConfigSchema, ReadmeTableNamesEverySchemaKeyOnceAndNoOther) {
  std::multiset<std::string> named;
  for (const ReadmeRow& row : readme_table()) named.insert(row.key);
  const std::set<std::string> declared = schema_keys();
  for (const std::string& key : declared) {
    EXPECT_EQ(named.count(key), 1u)
        << "the README's configuration table does not name " << key << " in exactly one row";
  }
  for (const std::string& key : named) {
    EXPECT_EQ(declared.count(key), 1u)
        << "the README's configuration table names " << key << ", which the schema does not have";
  }
}

TEST(ConfigSchema, ReadmeTableGivesEachKeyItsDefaultWhenOmitted) {
  const auto rows = readme_rows_by_key();
  const Config defaults;
  const auto check = [&](const std::string& name, const auto& key, const auto& owner) {
    const auto row = rows.find(name);
    if (row == rows.end()) return;  // an unnamed key is the test above's failure
    const bool required = std::visit([](const auto& k) { return k.required; }, key);
    if (required || row->second.omitted == kRequired) {
      EXPECT_TRUE(required && row->second.omitted == kRequired)
          << "README " << name << ": \"" << row->second.omitted << "\" if omitted, but the key is "
          << (required ? "required" : "optional");
    } else {
      EXPECT_TRUE(text_reads_as(key, row->second.omitted, owner))
          << "README " << name << " if omitted";
    }
  };
  for (const auto& key : schema::schema().keys) {
    check(schema::path_of(key), key, defaults);
  }
  for (const auto& key : schema::schema().motor_keys) {
    check(kMotorPrefix + schema::path_of(key), key, defaults.motors[0]);
  }
  const auto motors = rows.find(schema::kMotorsKey);
  ASSERT_NE(motors, rows.end());
  EXPECT_EQ(motors->second.omitted, kRequired);
}

// The shipped column is what config/bytewrist.yaml holds: the defaults, and for the motors their
// IDs and tuned gains.
TEST(ConfigSchema, ReadmeTableShowsTheShippedFilesValues) {
  const auto rows = readme_rows_by_key();
  const auto shipped = load_config_file(kShippedPath);
  ASSERT_TRUE(shipped) << shipped.error().what();
  for (const auto& key : schema::schema().keys) {
    const auto row = rows.find(schema::path_of(key));
    if (row == rows.end()) continue;
    EXPECT_TRUE(text_reads_as(key, row->second.shipped, *shipped))
        << "README " << row->first << " shipped";
  }
  for (const auto& key : schema::schema().motor_keys) {
    const auto row = rows.find(kMotorPrefix + schema::path_of(key));
    if (row == rows.end()) continue;
    const auto values = per_motor(row->second.shipped, shipped->motors.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      EXPECT_TRUE(text_reads_as(key, values[i], shipped->motors[i]))
          << "README " << row->first << " shipped, motors[" << i << "]";
    }
  }
  const auto motors = rows.find(schema::kMotorsKey);
  ASSERT_NE(motors, rows.end());
  EXPECT_EQ(motors->second.shipped, std::to_string(shipped->motors.size()) + " entries");
}

TEST(ConfigSchema, FuzzDictionaryHoldsEveryKeyName) {
  const std::string dictionary = text_of(BYTEWRIST_SOURCE_DIR "/fuzz/config_loader.dict");
  std::set<std::string> names = {schema::kMotorsKey};
  for (const auto& key : schema::schema().keys) {
    std::stringstream path(schema::path_of(key));
    for (std::string name; std::getline(path, name, '.');) names.insert(name);
  }
  for (const auto& key : schema::schema().motor_keys) {
    names.insert(schema::path_of(key));
  }
  for (const std::string& name : names) {
    EXPECT_TRUE(dictionary.find("\"" + name + ": \"") != std::string::npos)
        << "fuzz/config_loader.dict lacks \"" << name << ": \"";
  }
}

}  // namespace
}  // namespace bytewrist::config
