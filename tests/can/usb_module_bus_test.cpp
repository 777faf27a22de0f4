// The USB-CAN module's transport on a real pseudo-terminal: the test holds the master end, the bus
// opens the slave as it opens /dev/ttyUSB0.
#include "bytewrist/can/usb_module_bus.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "bytewrist/can/open_bus.hpp"
#include "bytewrist/rt/clock.hpp"

namespace bytewrist::can {
namespace {

using Bytes = std::vector<std::uint8_t>;

const Bytes kWorkedExample = {0x41, 0x54, 0x90, 0x07, 0xe8, 0x0c, 0x08, 0x05, 0x70,
                              0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x0d, 0x0a};

CanFrame worked_frame() {
  CanFrame f;
  f.id = 0x1200FD01;
  f.data = {0x05, 0x70, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00};
  return f;
}

// The module's side of the line.
class ModuleEnd {
 public:
  ModuleEnd() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    EXPECT_GE(master_, 0);
    EXPECT_EQ(::grantpt(master_), 0);
    EXPECT_EQ(::unlockpt(master_), 0);
    device_ = ::ptsname(master_);
  }
  ~ModuleEnd() { close(); }
  const std::string& device() const { return device_; }
  void write(const Bytes& bytes) const {
    ASSERT_EQ(::write(master_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  // Whatever the host wrote, waiting up to a second for `want` bytes.
  Bytes read(std::size_t want) const {
    Bytes out;
    const MonotonicTime deadline = rt::now() + std::chrono::seconds(1);
    while (out.size() < want && rt::now() < deadline) {
      pollfd p{master_, POLLIN, 0};
      ::poll(&p, 1, 50);
      std::array<std::uint8_t, 256> buffer{};
      const ssize_t n = ::read(master_, buffer.data(), buffer.size());
      if (n > 0) out.insert(out.end(), buffer.begin(), buffer.begin() + n);
    }
    return out;
  }
  void close() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  int master_ = -1;
  std::string device_;
};

// Reads until `want` frames came or `wait` passed.
std::vector<CanFrame> receive(CanBus& bus, std::size_t want,
                              std::chrono::milliseconds wait = std::chrono::seconds(1)) {
  std::vector<CanFrame> frames;
  const MonotonicTime deadline = rt::now() + wait;
  while (frames.size() < want && rt::now() < deadline) {
    std::array<CanFrame, 16> batch{};
    const auto got = bus.receive_batch(batch);
    if (!got) break;
    frames.insert(frames.end(), batch.begin(), batch.begin() + *got);
    if (*got == 0) ::usleep(2000);
  }
  return frames;
}

UsbModuleBus open_on(const ModuleEnd& module, std::vector<CanFilter> filters = {}) {
  auto bus = UsbModuleBus::open({module.device(), 921600, std::move(filters)});
  EXPECT_TRUE(bus.has_value()) << (bus ? "" : bus.error().message);
  return std::move(*bus);
}

TEST(UsbModuleBus, ABatchGoesOutAsItsPacketsInOrder) {
  ModuleEnd module;
  auto bus = open_on(module);
  CanFrame second = worked_frame();
  second.id = 0x1200FD02;
  const std::array<CanFrame, 2> frames{worked_frame(), second};
  const auto sent = bus.send_batch(frames);
  ASSERT_TRUE(sent.has_value());
  EXPECT_EQ(*sent, 2u);
  Bytes expected = kWorkedExample;
  Bytes packet2 = kWorkedExample;
  packet2[5] = 0x14;  // (0x1200FD02 << 3) | 4 ends in 0x14
  expected.insert(expected.end(), packet2.begin(), packet2.end());
  EXPECT_EQ(module.read(expected.size()), expected);
  EXPECT_EQ(bus.counters().tx, 2u);
}

TEST(UsbModuleBus, APacketSplitAcrossReadsAndNoiseBeforeItComeOutAsOneFrame) {
  ModuleEnd module;
  auto bus = open_on(module);
  module.write({0x00, 'A', 'T', 0x13, 0x0d, 0x0a});
  module.write(Bytes(kWorkedExample.begin(), kWorkedExample.begin() + 5));
  EXPECT_TRUE(receive(bus, 1, std::chrono::milliseconds(50)).empty());
  module.write(Bytes(kWorkedExample.begin() + 5, kWorkedExample.end()));
  EXPECT_EQ(receive(bus, 1), std::vector<CanFrame>{worked_frame()});
  EXPECT_GT(bus.skipped_bytes(), 0u);
}

TEST(UsbModuleBus, FiltersApplyInTheBusAsTheKernelWouldForSocketCan) {
  ModuleEnd module;
  auto bus = open_on(module, {{0x0000FD01, 0xFFFF, true}});
  Bytes other = kWorkedExample;
  other[5] = 0x14;  // motor 2
  Bytes both = other;
  both.insert(both.end(), kWorkedExample.begin(), kWorkedExample.end());
  module.write(both);
  EXPECT_EQ(receive(bus, 2, std::chrono::milliseconds(100)), std::vector<CanFrame>{worked_frame()});
}

TEST(UsbModuleBus, AnUnpluggedModuleIsTheInterfaceDown) {
  ModuleEnd module;
  auto bus = open_on(module);
  module.close();
  std::array<CanFrame, 4> batch{};
  const auto got = bus.receive_batch(batch);
  ASSERT_FALSE(got.has_value());
  EXPECT_EQ(got.error(), ReceiveError::interface_down);
  EXPECT_EQ(bus.state(), BusState::interface_down);
  EXPECT_FALSE(link_is_up(bus));
  const auto sent = bus.send_batch(std::array<CanFrame, 1>{worked_frame()});
  ASSERT_FALSE(sent.has_value());
  EXPECT_EQ(sent.error(), SendError::interface_down);
}

TEST(UsbModuleBus, AModulePluggedInAgainIsUpAgain) {
  const std::string link = ::testing::TempDir() + "usb_module_bus_replug";
  auto module = std::make_unique<ModuleEnd>();
  ::unlink(link.c_str());
  ASSERT_EQ(::symlink(module->device().c_str(), link.c_str()), 0);
  auto opened = UsbModuleBus::open({link, 921600, {}});
  ASSERT_TRUE(opened.has_value()) << opened.error().message;
  UsbModuleBus& bus = *opened;
  module.reset();  // unplugged
  std::array<CanFrame, 4> batch{};
  EXPECT_FALSE(bus.receive_batch(batch).has_value());
  EXPECT_EQ(bus.state(), BusState::interface_down);
  module = std::make_unique<ModuleEnd>();  // plugged in again, at the same path
  ::unlink(link.c_str());
  ASSERT_EQ(::symlink(module->device().c_str(), link.c_str()), 0);
  const MonotonicTime deadline = rt::now() + std::chrono::seconds(2);
  while (bus.state() == BusState::interface_down && rt::now() < deadline) {
    (void)bus.receive_batch(batch);  // the bus tries the device again now and then
    ::usleep(10000);
  }
  EXPECT_EQ(bus.state(), BusState::ok);
  module->write(kWorkedExample);
  EXPECT_EQ(receive(bus, 1), std::vector<CanFrame>{worked_frame()});
  ::unlink(link.c_str());
}

TEST(UsbModuleBus, TheFactoryOpensTheModuleByItsInterfaceString) {
  ModuleEnd module;
  auto bus = open_bus("robstride-usb:" + module.device() + "@115200", {});
  ASSERT_TRUE(bus.has_value()) << bus.error().message;
  EXPECT_NE(dynamic_cast<UsbModuleBus*>(bus->get()), nullptr);
  EXPECT_TRUE(link_is_up(**bus));
}

TEST(UsbModuleBus, AMissingDeviceIsNoSuchInterfaceAndSaysSo) {
  auto bus = open_bus("robstride-usb:/nonexistent/ttyUSB9", {});
  ASSERT_FALSE(bus.has_value());
  EXPECT_EQ(bus.error().kind, OpenError::Kind::no_such_interface);
  EXPECT_NE(bus.error().message.find("/nonexistent/ttyUSB9"), std::string::npos);
}

}  // namespace
}  // namespace bytewrist::can
