// bytewrist-emu --adapter-pty PATH: the emulated drives behind the maker's USB-CAN module. A
// pseudo-terminal linked at PATH is the module's serial device; the host's AT packets written to
// it reach the drives when the module's timing (emu/usb_module_link.hpp: the serial line at its
// baud, the CAN bus at its bit rate, USB delivery in 1 ms frames) says, and the drives' replies
// come back as packets at the time the host could read them. Besides the drives' fault
// injections, the control lines "garbage N" (N bytes of serial noise to the host, AT leads among
// them, ending in one cut short) and "unplug" (the device goes away: the pty closes, the link is
// removed).
#pragma once

#include <signal.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/emu/emulator.hpp"
#include "bytewrist/emu/usb_module_link.hpp"
#include "bytewrist/robstride/at_packet.hpp"

namespace bytewrist::emu_program {

// The module's device: a pty master, its slave held open (so that the master never reads a
// hang-up while no host has the device open) and set raw, and the link at `path` to the slave.
class AdapterPty {
 public:
  // An error sentence when the pty or the link cannot be made.
  static Expected<AdapterPty, std::string> create(const std::string& path);
  AdapterPty(AdapterPty&& other) noexcept;
  AdapterPty& operator=(AdapterPty&&) = delete;
  ~AdapterPty();

  int fd() const { return master_; }
  const std::string& device() const { return device_; }
  bool plugged() const { return master_ >= 0; }
  // Closes the device and removes the link: the host's reads and writes fail as at an unplug.
  void unplug();

 private:
  AdapterPty(int master, int slave, std::string device, std::string link);
  int master_ = -1;
  int slave_ = -1;
  std::string device_;  // /dev/pts/N
  std::string link_;
};

class AdapterLoop {
 public:
  // `on_control` gets each control line that is not the module's own ("garbage N", "unplug").
  AdapterLoop(emu::Emulator& emulator, AdapterPty& pty, const emu::UsbModuleTiming& timing,
              int control_fd, std::function<std::vector<std::string>()> read_control,
              std::function<void(const std::string&, MonotonicTime)> on_control,
              std::function<void()> after_turn, const sigset_t& wait_mask, std::uint64_t seed,
              MonotonicTime start);

  void run(const volatile sig_atomic_t& stop);
  std::uint64_t frames_in() const { return frames_in_; }
  std::uint64_t frames_out() const { return frames_out_; }
  std::uint64_t dropped() const { return link_.dropped(); }
  std::uint64_t skipped_bytes() const { return parser_.skipped_bytes(); }

 private:
  struct Timed {
    CanFrame frame;
    MonotonicTime at;
  };
  MonotonicTime next_event(MonotonicTime now) const;
  void wait(MonotonicTime until);
  void read_host(MonotonicTime now);
  void control(MonotonicTime now);
  void deliver(MonotonicTime now);
  void write_host(MonotonicTime now);
  void write_garbage(std::size_t bytes);
  void write_all(const std::vector<std::uint8_t>& bytes);

  emu::Emulator& emulator_;
  AdapterPty& pty_;
  emu::UsbModuleLink link_;
  int control_fd_;
  std::function<std::vector<std::string>()> read_control_;
  std::function<void(const std::string&, MonotonicTime)> on_control_;
  std::function<void()> after_turn_;
  sigset_t wait_mask_;
  std::mt19937_64 random_;
  robstride::at::PacketParser parser_;
  std::deque<Timed> to_drives_;  // on their way to the drives, in order
  std::deque<Timed> to_host_;    // on their way to the host, in order
  bool control_ready_ = false;
  std::uint64_t frames_in_ = 0;
  std::uint64_t frames_out_ = 0;
};

}  // namespace bytewrist::emu_program
