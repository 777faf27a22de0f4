// arm_traffic: another controller's traffic on a shared bus, for the vcan tests. Each CAN ID given
// is one sender with a socket of its own, sending frames with that (extended) ID at HZ, in bursts
// of one burst period (4 ms: one sendmmsg per sender, so that three senders at 1 kHz cost the
// guest a few hundred system calls a second, not thousands) on absolute deadlines, each frame's
// payload counting up. Prints `ready`, and at the end (after SECONDS, or at SIGTERM/SIGINT)
// `sent ID N FAILED` per sender (FAILED: bursts the bus refused, e.g. a full queue).
//   arm_traffic IFACE HZ SECONDS ID...
#include <signal.h>
#include <time.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bytewrist/can/socketcan_bus.hpp"

using namespace bytewrist::can;

namespace {

volatile sig_atomic_t stop_requested = 0;
void on_stop_signal(int) {
  stop_requested = 1;
}

constexpr long kBurstNs = 4'000'000;
constexpr std::size_t kMaxBurst = 64;

struct Sender {
  SocketCanBus bus;
  std::uint32_t id;
  std::uint64_t sent = 0;
  std::uint64_t failed = 0;
};

void advance(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1'000'000'000) {
    t.tv_nsec -= 1'000'000'000;
    ++t.tv_sec;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: arm_traffic IFACE HZ SECONDS ID...\n");
    return 2;
  }
  const double hz = std::atof(argv[2]);
  const double seconds = std::atof(argv[3]);
  const auto burst = static_cast<std::size_t>(hz * kBurstNs / 1e9 + 0.5);
  if (burst == 0 || burst > kMaxBurst || seconds <= 0) {
    std::fprintf(stderr, "arm_traffic: HZ must give 1 to %zu frames per 4 ms, SECONDS > 0\n",
                 kMaxBurst);
    return 2;
  }
  std::vector<Sender> senders;
  for (int i = 4; i < argc; ++i) {
    SocketCanOptions options;
    options.interface = argv[1];
    options.filters = {CanFilter{0, 0x1FFFFFFF, true}};  // receive nothing but ID 0 (never sent)
    auto bus = SocketCanBus::open(options);
    if (!bus) {
      std::fprintf(stderr, "arm_traffic: %s\n", bus.error().message.c_str());
      return 1;
    }
    senders.push_back(
        Sender{std::move(*bus), static_cast<std::uint32_t>(std::strtoul(argv[i], nullptr, 16))});
  }
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);

  std::printf("ready\n");
  std::fflush(stdout);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const auto bursts = static_cast<long>(seconds * 1e9 / kBurstNs);
  std::array<bytewrist::CanFrame, kMaxBurst> frames{};
  for (long n = 0; n < bursts && !stop_requested; ++n) {
    for (Sender& s : senders) {
      for (std::size_t k = 0; k < burst; ++k) {
        frames[k].id = s.id;
        frames[k].extended = true;
        frames[k].len = 8;
        const std::uint64_t count = s.sent + k;
        for (int b = 0; b < 8; ++b) frames[k].data[b] = static_cast<std::uint8_t>(count >> (8 * b));
      }
      const auto sent = s.bus.send_batch(std::span(frames.data(), burst));
      if (sent) {
        s.sent += *sent;
      } else {
        ++s.failed;
      }
    }
    advance(next, kBurstNs);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  for (const Sender& s : senders) {
    std::printf("sent %08X %llu %llu\n", s.id, static_cast<unsigned long long>(s.sent),
                static_cast<unsigned long long>(s.failed));
  }
  return 0;
}
