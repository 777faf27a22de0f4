#include "bytewrist/can/open_bus.hpp"

#include "bytewrist/can/usb_module_bus.hpp"
#include "bytewrist/robstride/interface_address.hpp"

namespace bytewrist::can {

Expected<std::unique_ptr<CanBus>, OpenError> open_bus(const std::string& interface,
                                                      std::vector<CanFilter> filters) {
  const auto address = robstride::parse_interface_address(interface);
  if (!address) {
    return unexpected(OpenError{OpenError::Kind::bad_interface_name, EINVAL,
                                "interface " + address.error().message()});
  }
  if (address->kind == robstride::InterfaceAddress::Kind::usb_module) {
    auto bus = UsbModuleBus::open({address->name, address->baud, std::move(filters)});
    if (!bus) return unexpected(bus.error());
    return std::unique_ptr<CanBus>(std::make_unique<UsbModuleBus>(std::move(*bus)));
  }
  SocketCanOptions options;
  options.interface = address->name;
  options.filters = std::move(filters);
  auto bus = SocketCanBus::open(options);
  if (!bus) return unexpected(bus.error());
  return std::unique_ptr<CanBus>(std::make_unique<SocketCanBus>(std::move(*bus)));
}

bool link_is_up(const CanBus& bus) {
  if (const auto* socketcan = dynamic_cast<const SocketCanBus*>(&bus)) {
    return socketcan->link_is_up();
  }
  return bus.state() != BusState::interface_down;
}

}  // namespace bytewrist::can
