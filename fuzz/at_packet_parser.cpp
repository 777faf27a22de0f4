// libFuzzer harness of the USB-CAN module's packet parser: any byte stream, fed whole and in
// in reads of any size. Input: byte 0 picks the chunk size (1..32); the rest is the serial stream.
// Invariants: never a crash, UB or hang; every frame yielded is one the codec accepts (a DLC of at
// most 8, an ID within its format) and re-encodes to a packet that decodes to itself and occurs in
// the stream, in order; how the stream is cut into reads changes nothing; the bytes accounted
// for (packets yielded or rejected, bytes skipped) never exceed the bytes fed.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "bytewrist/robstride/at_packet.hpp"
#include "fuzz_check.hpp"

namespace at = bytewrist::robstride::at;

namespace {

std::vector<bytewrist::CanFrame> parse(std::span<const std::uint8_t> stream, std::size_t chunk,
                                       at::PacketParser& parser) {
  std::vector<bytewrist::CanFrame> frames;
  std::size_t fed = 0;
  while (fed < stream.size()) {
    const std::size_t n = std::min(chunk, stream.size() - fed);
    FUZZ_CHECK(parser.feed(stream.subspan(fed, n)) == n);  // room: at most a packet is kept
    fed += n;
    while (auto frame = parser.next()) frames.push_back(*frame);
  }
  return frames;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 32;
  const std::span<const std::uint8_t> stream(data + 1, size - 1);

  at::PacketParser whole_parser;
  at::PacketParser chunked_parser;
  const auto whole = parse(stream, at::PacketParser::kBuffer - at::kMaxPacket, whole_parser);
  const auto chunked = parse(stream, chunk, chunked_parser);
  FUZZ_CHECK(whole == chunked);

  std::size_t packet_bytes = 0;
  auto search_from = stream.begin();
  for (const bytewrist::CanFrame& frame : whole) {
    FUZZ_CHECK(frame.len <= 8);
    FUZZ_CHECK(frame.id <= (frame.extended ? 0x1FFFFFFFu : 0x7FFu));
    at::Packet packet{};
    const std::size_t n = at::encode(frame, packet);
    FUZZ_CHECK(n == at::packet_size(frame.len));
    FUZZ_CHECK(at::decode(std::span<const std::uint8_t>(packet.data(), n)) == frame);
    search_from = std::search(search_from, stream.end(), packet.begin(), packet.begin() + n);
    FUZZ_CHECK(search_from != stream.end());
    search_from += static_cast<std::ptrdiff_t>(n);
    packet_bytes += n;
  }
  FUZZ_CHECK(packet_bytes + whole_parser.skipped_bytes() +
                 at::kOverhead * whole_parser.rejected_packets() <=
             stream.size());
  return 0;
}
