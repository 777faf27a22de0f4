#include "bytewrist/loop/assembly.hpp"

#include <algorithm>

#include "bytewrist/config/controller_settings.hpp"

namespace bytewrist::loop {

namespace {

std::size_t recorder_capacity(const config::Config& config) {
  return std::max<std::size_t>(
      1, static_cast<std::size_t>(config.recorder.seconds * config.loop.rate_hz));
}

}  // namespace

Assembly::Assembly(const config::Config& config, control::Controller built, can::CanBus& bus)
    : controller(std::move(built)),
      recorder(recorder_capacity(config)),
      loop(config, controller, bus, channels, &recorder) {}

Expected<std::unique_ptr<Assembly>, control::ControllerSetupError> assemble(
    const config::Config& config, can::CanBus& bus) {
  auto controller = control::Controller::create(config::controller_settings(config));
  if (!controller) return unexpected(controller.error());
  return std::make_unique<Assembly>(config, std::move(*controller), bus);
}

rt::RtRequest loop_rt_request(const config::Config& config) {
  return rt::RtRequest{config.loop.rt_priority, config.loop.cpu, config.loop.lock_memory};
}

}  // namespace bytewrist::loop
