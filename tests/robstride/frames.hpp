// Test helpers: frames written as cansend text, printed as cansend text in failure messages.
#pragma once

#include <gtest/gtest.h>

#include <ostream>
#include <string_view>

#include "bytewrist/base/can_frame.hpp"
#include "bytewrist/robstride/frame_text.hpp"
#include "bytewrist/robstride/models.hpp"

namespace bytewrist {

inline void PrintTo(const CanFrame& frame, std::ostream* os) {
  *os << robstride::format_cansend(frame).view() << " (len " << int{frame.len} << ")";
}

namespace robstride::test {

inline CanFrame frame(std::string_view text) {
  const auto parsed = parse_cansend(text);
  if (!parsed) {
    ADD_FAILURE() << "bad test frame " << text << ": " << parsed.error().message();
    return CanFrame{};
  }
  return *parsed;
}

inline const ModelRanges& rs03() {
  static const ModelRanges r = *find_model("RS03");
  return r;
}

}  // namespace robstride::test
}  // namespace bytewrist
