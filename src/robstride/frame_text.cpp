#include "bytewrist/robstride/frame_text.hpp"

#include <optional>

namespace bytewrist::robstride {

namespace {

using Result = Expected<CanFrame, FrameTextError>;

Unexpected<FrameTextError> fail(FrameTextErrorKind kind) {
  return unexpected(FrameTextError{kind});
}

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

// Splits off the next blank-separated token; empty when none is left.
std::string_view next_token(std::string_view& rest) {
  rest = trim(rest);
  std::size_t end = 0;
  while (end < rest.size() && !is_blank(rest[end])) ++end;
  const std::string_view token = rest.substr(0, end);
  rest.remove_prefix(end);
  return token;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<std::uint32_t> parse_hex(std::string_view s) {
  if (s.empty() || s.size() > 8) return std::nullopt;
  std::uint32_t v = 0;
  for (char c : s) {
    const int d = hex_digit(c);
    if (d < 0) return std::nullopt;
    v = v << 4 | static_cast<std::uint32_t>(d);
  }
  return v;
}

// 3 hex digits: standard identifier; 8: extended (can-utils' rule).
Status<FrameTextError> parse_identifier(std::string_view s, CanFrame& frame) {
  const auto id = parse_hex(s);
  if (!id || (s.size() != 3 && s.size() != 8)) return fail(FrameTextErrorKind::bad_identifier);
  frame.extended = s.size() == 8;
  if (*id > (frame.extended ? 0x1FFFFFFFu : 0x7FFu)) {
    return fail(FrameTextErrorKind::bad_identifier);
  }
  frame.id = *id;
  return Ok{};
}

bool is_hex_byte(std::string_view s) {
  return s.size() == 2 && hex_digit(s[0]) >= 0 && hex_digit(s[1]) >= 0;
}

std::uint8_t hex_byte(std::string_view s) {
  return static_cast<std::uint8_t>(hex_digit(s[0]) << 4 | hex_digit(s[1]));
}

// A default-format candump line: [(time)] IFACE ID [N] B0 B1 ... (ASCII column after -a ignored).
Result parse_candump_default(std::string_view line) {
  std::string_view rest = line;
  std::string_view previous;
  std::string_view token = next_token(rest);
  while (!token.empty() && !(token.front() == '[' && token.back() == ']')) {
    previous = token;
    token = next_token(rest);
  }
  if (token.empty() || previous.empty()) return fail(FrameTextErrorKind::not_a_frame);
  CanFrame frame;
  if (auto ok = parse_identifier(previous, frame); !ok) return unexpected(ok.error());
  const std::string_view count = token.substr(1, token.size() - 2);
  if (count.size() != 1 || count[0] < '0' || count[0] > '8') {
    return fail(FrameTextErrorKind::bad_length);
  }
  frame.len = static_cast<std::uint8_t>(count[0] - '0');
  std::string_view after = rest;
  if (next_token(after) == "remote") return fail(FrameTextErrorKind::remote_frame);
  for (std::uint8_t i = 0; i < frame.len; ++i) {
    const std::string_view byte = next_token(rest);
    if (byte.empty()) return fail(FrameTextErrorKind::bad_length);
    if (!is_hex_byte(byte)) return fail(FrameTextErrorKind::bad_data);
    frame.data[i] = hex_byte(byte);
  }
  return frame;
}

}  // namespace

std::string_view FrameTextError::message() const {
  switch (kind) {
    case FrameTextErrorKind::empty:
      return "empty line";
    case FrameTextErrorKind::bad_identifier:
      return "identifier must be 3 (standard) or 8 (extended) hex digits in range";
    case FrameTextErrorKind::bad_data:
      return "data must be up to 8 bytes of 2 hex digits";
    case FrameTextErrorKind::bad_length:
      return "length [N] must be 0..8 and match the data";
    case FrameTextErrorKind::remote_frame:
      return "remote (RTR) frame carries no data";
    case FrameTextErrorKind::not_a_frame:
      return "not a cansend frame or a candump line";
  }
  return "frame text error";
}

Result parse_cansend(std::string_view text) {
  text = trim(text);
  if (text.empty()) return fail(FrameTextErrorKind::empty);
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) return fail(FrameTextErrorKind::not_a_frame);
  CanFrame frame;
  if (auto ok = parse_identifier(text.substr(0, hash), frame); !ok) return unexpected(ok.error());
  std::string_view data = text.substr(hash + 1);
  if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) {
    return fail(FrameTextErrorKind::remote_frame);
  }
  frame.len = 0;
  while (!data.empty()) {
    if (data.front() == '.') {
      data.remove_prefix(1);
      continue;
    }
    if (frame.len == 8 || !is_hex_byte(data.substr(0, 2))) {
      return fail(FrameTextErrorKind::bad_data);
    }
    frame.data[frame.len++] = hex_byte(data.substr(0, 2));
    data.remove_prefix(2);
  }
  return frame;
}

Result parse_candump_line(std::string_view line) {
  line = trim(line);
  if (line.empty()) return fail(FrameTextErrorKind::empty);
  std::string_view rest = line;
  const std::string_view first = next_token(rest);
  if (rest.empty()) return parse_cansend(first);  // a bare ID#DATA
  if (first.front() == '(' && first.back() == ')') {
    // candump -L: (time) IFACE ID#DATA; the default format may carry a (time) too (-t).
    std::string_view after_iface = rest;
    next_token(after_iface);
    const std::string_view frame_token = next_token(after_iface);
    if (frame_token.find('#') != std::string_view::npos) return parse_cansend(frame_token);
  }
  return parse_candump_default(line);
}

FrameText format_cansend(const CanFrame& frame) {
  constexpr char kHex[] = "0123456789ABCDEF";
  FrameText text;
  const int digits = frame.extended ? 8 : 3;
  for (int i = digits - 1; i >= 0; --i) text.chars[text.size++] = kHex[(frame.id >> (4 * i)) & 0xF];
  text.chars[text.size++] = '#';
  const std::uint8_t len = frame.len > 8 ? 8 : frame.len;
  for (std::uint8_t i = 0; i < len; ++i) {
    text.chars[text.size++] = kHex[frame.data[i] >> 4];
    text.chars[text.size++] = kHex[frame.data[i] & 0xF];
  }
  return text;
}

}  // namespace bytewrist::robstride
