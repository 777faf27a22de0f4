// libFuzzer harness of the CAN frame text parsers (cansend ID#DATA and candump lines, the input of
// `bytewristctl decode`). Input: one line of text.
// Invariants: never a crash or UB, never a read past the text; every error has a message; a parsed
// frame has a length of at most 8 and an identifier within its 11 or 29 bits; formatting a parsed
// frame and parsing that again gives the same frame.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "bytewrist/robstride/frame_text.hpp"
#include "fuzz_check.hpp"

namespace rs = bytewrist::robstride;

namespace {

void check_parsed(const bytewrist::Expected<bytewrist::CanFrame, rs::FrameTextError>& parsed) {
  if (!parsed) {
    FUZZ_CHECK(!parsed.error().message().empty());
    return;
  }
  FUZZ_CHECK(parsed->len <= 8);
  FUZZ_CHECK(parsed->id <= (parsed->extended ? 0x1FFFFFFFu : 0x7FFu));
  const auto again = rs::parse_cansend(rs::format_cansend(*parsed).view());
  FUZZ_CHECK(again.has_value());
  FUZZ_CHECK(again->id == parsed->id && again->extended == parsed->extended);
  FUZZ_CHECK(again->len == parsed->len);
  for (std::uint8_t i = 0; i < parsed->len; ++i) FUZZ_CHECK(again->data[i] == parsed->data[i]);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  check_parsed(rs::parse_cansend(text));
  check_parsed(rs::parse_candump_line(text));
  return 0;
}
