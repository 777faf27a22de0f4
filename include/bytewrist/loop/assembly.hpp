// The daemon's control loop put together, in one place for the daemon, the loop benchmark and the
// loop's tests: the controller built from the config, the channels to the other threads, the
// flight recorder sized for the configured history (recorder.seconds at loop.rate_hz), and the
// loop over the given bus. `config` and `bus` must outlive the assembly.
#pragma once

#include <memory>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/can/bus.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/control/controller.hpp"
#include "bytewrist/loop/control_loop.hpp"
#include "bytewrist/loop/flight_recorder.hpp"
#include "bytewrist/rt/setup.hpp"

namespace bytewrist::loop {

struct Assembly {
  Assembly(const config::Config& config, control::Controller built, can::CanBus& bus);
  Assembly(const Assembly&) = delete;
  Assembly& operator=(const Assembly&) = delete;

  control::Controller controller;
  LoopChannels channels;
  FlightRecorder recorder;
  ControlLoop loop;  // refers to the three above
};

// Fails only when the controller cannot be built from the config (which the config's own checks
// have normally refused already).
Expected<std::unique_ptr<Assembly>, control::ControllerSetupError> assemble(
    const config::Config& config, can::CanBus& bus);

// The real-time set-up the config asks of the loop thread.
rt::RtRequest loop_rt_request(const config::Config& config);

}  // namespace bytewrist::loop
