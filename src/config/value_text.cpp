// Configuration values as error messages and the schema tests show them.
#include <cstdio>

#include "bytewrist/config/schema.hpp"

namespace bytewrist::config::schema {

// Short, exact numbers ("0.96", not "0.960000").
std::string value_text(double value) {
  std::string text = std::to_string(value);
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  return text;
}

std::string value_text(int value) {
  return std::to_string(value);
}

std::string value_text(unsigned mode) {
  char text[16];
  std::snprintf(text, sizeof text, "0%o", mode);
  return text;
}

std::string value_text(bool value) {
  return value ? "true" : "false";
}

std::string value_text(const std::string& value) {
  return value;
}

std::string value_text(const Matrix3& matrix) {
  std::string text = "[";
  for (const auto& row : matrix) {
    text += text.size() > 1 ? ", [" : "[";
    for (std::size_t c = 0; c < row.size(); ++c) text += (c > 0 ? ", " : "") + value_text(row[c]);
    text += "]";
  }
  return text + "]";
}

}  // namespace bytewrist::config::schema
