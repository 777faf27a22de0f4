// libFuzzer harness of the RobStride frame decoder: any frame, any model, every decode entry point.
// Input: bytes 0-3 identifier (little-endian, all 32 bits, so over-wide IDs occur too); byte 4:
// bit 0 set = standard frame, bits 1-4 the length (0..15, so over-long DLCs occur), bits 5-7 the
// model; bytes 5-12 the data; missing bytes are 0.
// Invariants: never a crash or UB; every error has a message; a decoded status or command holds
// finite values within the model's range; a decoded frame re-encodes to exactly itself (the free
// byte 7 of types 23-25 as 00); the addressed decoders accept only frames addressed as they
// require.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "bytewrist/robstride/protocol.hpp"
#include "fuzz_check.hpp"

namespace rs = bytewrist::robstride;

namespace {

bool within(double value, double limit) {
  return std::isfinite(value) && std::abs(value) <= limit * (1 + 1e-12);
}

void check_values(const rs::Message& message, const rs::ModelRanges& r) {
  if (const auto* f = std::get_if<rs::Feedback>(&message)) {
    FUZZ_CHECK(within(f->position, r.position) && within(f->velocity, r.velocity));
    FUZZ_CHECK(within(f->torque, r.torque));
    FUZZ_CHECK(std::isfinite(f->temperature) && f->temperature >= 0 && f->temperature <= 6553.5);
  }
  if (const auto* c = std::get_if<rs::OperationControl>(&message)) {
    const rs::OperationCommand& x = c->command;
    FUZZ_CHECK(within(x.position, r.position) && within(x.velocity, r.velocity));
    FUZZ_CHECK(within(x.torque, r.torque) && within(x.kp, r.kp_max) && within(x.kd, r.kd_max));
    FUZZ_CHECK(x.kp >= 0 && x.kd >= 0);
  }
}

void check_decoded(const bytewrist::CanFrame& frame,
                   const bytewrist::Expected<rs::Message, rs::DecodeError>& decoded,
                   const rs::ModelRanges& ranges) {
  if (!decoded) {
    FUZZ_CHECK(!decoded.error().message().empty());
    return;
  }
  FUZZ_CHECK(!rs::message_name(*decoded).empty());
  check_values(*decoded, ranges);
  if (std::holds_alternative<rs::FirmwareVersion>(*decoded)) return;  // last byte unspecified
  const auto encoded = rs::encode(*decoded, ranges);
  FUZZ_CHECK(encoded.has_value());
  bytewrist::CanFrame expected = frame;
  // Byte 7 of types 23-25 is free on the bus and sent as 00.
  if (std::holds_alternative<rs::SetBaudRate>(*decoded) ||
      std::holds_alternative<rs::SetActiveReport>(*decoded) ||
      std::holds_alternative<rs::SetProtocol>(*decoded)) {
    expected.data[7] = 0;
  }
  FUZZ_CHECK(encoded->frame == expected);
  FUZZ_CHECK(!encoded->clamped);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::uint8_t input[13] = {};
  std::memcpy(input, data, size < sizeof input ? size : sizeof input);

  bytewrist::CanFrame frame;
  frame.id = std::uint32_t{input[0]} | std::uint32_t{input[1]} << 8 |
             std::uint32_t{input[2]} << 16 | std::uint32_t{input[3]} << 24;
  frame.extended = (input[4] & 1) == 0;
  frame.len = static_cast<std::uint8_t>((input[4] >> 1) & 0xF);
  std::memcpy(frame.data.data(), input + 5, 8);
  const auto models = rs::all_models();
  const rs::ModelRanges& ranges = models[(input[4] >> 5) % models.size()];

  check_decoded(frame, rs::decode(frame, ranges), ranges);
  check_decoded(frame, rs::decode(frame, rs::Direction::host_to_motor, ranges), ranges);
  check_decoded(frame, rs::decode(frame, rs::Direction::motor_to_host, ranges), ranges);

  const rs::MotorId motor = static_cast<rs::MotorId>(frame.id & 0xFF);
  const auto request = rs::decode_request(frame, motor, ranges);
  check_decoded(frame, request, ranges);
  if (request) FUZZ_CHECK(rs::motor_of(*request) == motor);

  const rs::BusMotor bus[] = {{1, ranges}, {2, ranges}, {3, ranges}};
  const auto reply = rs::decode_reply(frame, rs::kDefaultHostId, bus);
  check_decoded(frame, reply, ranges);
  if (reply) {
    const rs::MotorId from = rs::motor_of(*reply);
    FUZZ_CHECK(from >= 1 && from <= 3);
    // A status frame is taken whatever its host (a drive answers type 1 to the last host that
    // named itself); every other reply (a firmware version too) must be to this host, a type-0
    // reply to 0xFE.
    const auto host = rs::host_of(*reply);
    FUZZ_CHECK(host ? *host == rs::kDefaultHostId || std::holds_alternative<rs::Feedback>(*reply)
                    : std::holds_alternative<rs::DeviceIdReply>(*reply));
  }

  const auto feedback = rs::decode_feedback(frame, ranges);
  if (feedback) {
    check_values(rs::Message{*feedback}, ranges);
    const auto encoded = rs::encode_feedback(*feedback, ranges);
    FUZZ_CHECK(encoded.has_value() && encoded->frame == frame);
  } else {
    FUZZ_CHECK(!feedback.error().message().empty());
  }
  return 0;
}
