// Start-up's bounded wait for the CAN interface. On a robot can0 may appear or come up after the
// service starts (systemd-networkd, a USB adapter enumerating late), and systemd's ordering does
// not wait for a network interface: the daemon opens its bus once the interface exists and is up
// (the USB-CAN module: once its serial device exists), trying every 100 ms for at most
// `can.wait_for_interface` seconds, and says what it waits for.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/can/open_bus.hpp"

namespace bytewrist::daemon {

struct InterfaceWaitError {
  enum class Kind {
    open_failed,  // an error waiting cannot fix (no CAN in the kernel, a bad name, permissions)
    timed_out,    // the interface did not exist, or was not up, within the wait
    stopped,      // SIGTERM or SIGINT during the wait
  };
  Kind kind = Kind::open_failed;
  std::string message;  // complete, for the log
};

// Called when the wait starts and when what it waits for changes ("no such interface", "down").
using WaitReporter = std::function<void(const std::string& what)>;

// Opens the bus once its interface exists and is up. SIGTERM and SIGINT must be blocked in the
// calling thread: the wait takes them (sigtimedwait) and ends as `stopped`.
// `interface` in the interface syntax (can/open_bus.hpp).
Expected<std::unique_ptr<can::CanBus>, InterfaceWaitError> open_bus_when_up(
    const std::string& interface, const std::vector<can::CanFilter>& filters, double wait_seconds,
    const WaitReporter& report);

}  // namespace bytewrist::daemon
