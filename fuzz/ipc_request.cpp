// libFuzzer harness of the daemon's socket request parser (include/bytewrist/ipc/request.hpp).
// Input: one request line.
// Invariants: never a crash, UB or uncaught exception; an accepted request respects the parser's
// promises (finite, bounded setpoint; subscribe rate within its range; not longer than the limit);
// a refused one says why.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "bytewrist/ipc/request.hpp"
#include "fuzz_check.hpp"

namespace ipc = bytewrist::ipc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const auto request = ipc::parse_request(line);
  if (!request) {
    FUZZ_CHECK(!request.error().message.empty());
    FUZZ_CHECK(!ipc::to_string(request.error().kind).empty());
    return 0;
  }
  FUZZ_CHECK(line.size() <= ipc::kMaxRequestLine);
  FUZZ_CHECK(!ipc::to_string(request->command).empty());
  if (request->command == ipc::Command::set) {
    for (double v : request->rpy) {
      FUZZ_CHECK(std::isfinite(v) && std::abs(v) <= ipc::kMaxSetpointMagnitude);
    }
  }
  if (request->command == ipc::Command::subscribe) {
    FUZZ_CHECK(request->hz >= ipc::kMinSubscribeHz && request->hz <= ipc::kMaxSubscribeHz);
  }
  return 0;
}
