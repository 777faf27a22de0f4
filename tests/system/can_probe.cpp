// can_probe: a small program for the vcan tests that holds a SocketCanBus open and prints, one line
// each, what the transport reports: `ready`, `state NAME` on every bus-state change, `frame
// ID#DATA` per data frame, `send-error NAME` per failed send, and `counters ...` at the end (after
// SECONDS, or at SIGTERM/SIGINT: tests stop it when done; SECONDS only bounds a forgotten probe).
//   can_probe IFACE SECONDS [SEND_ID]   (SEND_ID: send a frame with that hex ID every 50 ms)
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bytewrist/can/socketcan_bus.hpp"

using namespace bytewrist::can;
using bytewrist::MonotonicClock;

namespace {
volatile sig_atomic_t stop_requested = 0;
void on_stop_signal(int) {
  stop_requested = 1;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: can_probe IFACE SECONDS [SEND_ID]\n");
    return 2;
  }
  SocketCanOptions options;
  options.interface = argv[1];
  auto bus = SocketCanBus::open(options);
  if (!bus) {
    std::fprintf(stderr, "can_probe: %s\n", bus.error().message.c_str());
    return 1;
  }
  const auto end = MonotonicClock::now() + std::chrono::duration_cast<MonotonicClock::duration>(
                                               std::chrono::duration<double>(std::atof(argv[2])));
  const bool sends = argc > 3;
  bytewrist::CanFrame probe;
  if (sends) probe.id = static_cast<std::uint32_t>(std::strtoul(argv[3], nullptr, 16));

  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);

  std::printf("ready\n");
  std::fflush(stdout);
  BusState state = bus->state();
  while (!stop_requested && MonotonicClock::now() < end) {
    if (sends) {
      if (auto sent = bus->send(probe); !sent) {
        std::printf("send-error %s\n", std::string(to_string(sent.error())).c_str());
      }
    }
    const auto received = bus->receive(MonotonicClock::now() + std::chrono::milliseconds(50));
    if (bus->state() != state) {
      state = bus->state();
      std::printf("state %s\n", std::string(to_string(state)).c_str());
    }
    if (received) {
      std::printf("frame %08X#", received->frame.id);
      for (int i = 0; i < received->frame.len; ++i) std::printf("%02X", received->frame.data[i]);
      std::printf("\n");
    }
    std::fflush(stdout);
  }
  const BusCounters& c = bus->counters();
  std::printf("counters tx=%llu rx=%llu tx_dropped=%llu error_frames=%llu io_errors=%llu\n",
              static_cast<unsigned long long>(c.tx), static_cast<unsigned long long>(c.rx),
              static_cast<unsigned long long>(c.tx_dropped),
              static_cast<unsigned long long>(c.error_frames),
              static_cast<unsigned long long>(c.io_errors));
  return 0;
}
