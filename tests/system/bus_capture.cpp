// bus_capture IFACE: the whole bus in candump's log format (`(SECONDS.MICROS) IFACE ID#DATA`, the
// kernel's receive time), one line per frame on stdout, until SIGTERM/SIGINT, for the system kit.
// candump takes two system calls a frame; inside user-mode Linux, where each costs tens of
// microseconds, that cannot follow the 3 000 frames a second of a 500 Hz loop. This takes what
// arrived in batches (one recvmmsg), writes each batch at once, keeps going while the interface is
// down, and reports frames the socket dropped as candump -d does ("DROPCOUNT: ...").
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

namespace {

volatile sig_atomic_t stop_requested = 0;
void on_stop_signal(int) {
  stop_requested = 1;
}

constexpr int kBatch = 64;
struct alignas(cmsghdr) Control {
  char bytes[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
};

void put_hex(std::string& out, unsigned value, int digits) {
  static const char* kHex = "0123456789ABCDEF";
  for (int shift = (digits - 1) * 4; shift >= 0; shift -= 4) out += kHex[(value >> shift) & 0xF];
}

void put_frame(std::string& out, const timespec& stamp, const char* iface, const can_frame& f) {
  char time[40];
  std::snprintf(time, sizeof time, "(%lld.%06ld) ", static_cast<long long>(stamp.tv_sec),
                stamp.tv_nsec / 1000);
  out += time;
  out += iface;
  out += ' ';
  if (f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) {
    put_hex(out, f.can_id & (CAN_ERR_FLAG | CAN_EFF_MASK), 8);
  } else {
    put_hex(out, f.can_id & CAN_SFF_MASK, 3);
  }
  out += '#';
  if (f.can_id & CAN_RTR_FLAG) {
    out += 'R';
  } else {
    for (int i = 0; i < f.len && i < CAN_MAX_DLEN; ++i) put_hex(out, f.data[i], 2);
  }
  out += '\n';
}

bool write_all(const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(STDOUT_FILENO, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bus_capture IFACE\n");
    return 2;
  }
  const char* iface = argv[1];
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) {
    std::perror("bus_capture: socket(PF_CAN)");
    return 1;
  }
  const int on = 1;
  const can_err_mask_t all_errors = CAN_ERR_MASK;
  const int buffer = 8 << 20;  // seconds of a 500 Hz bus, should this process fall behind
  ::setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &all_errors, sizeof all_errors);
  ::setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  ::setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
  if (::setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &buffer, sizeof buffer) < 0) {
    ::setsockopt(s, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(::if_nametoindex(iface));
  if (address.can_ifindex == 0 ||
      ::bind(s, reinterpret_cast<sockaddr*>(&address), sizeof address) < 0) {
    std::fprintf(stderr, "bus_capture: cannot bind to %s: %s\n", iface, std::strerror(errno));
    return 1;
  }
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  ::sigaction(SIGTERM, &action, nullptr);
  ::sigaction(SIGINT, &action, nullptr);

  std::array<can_frame, kBatch> frames{};
  std::array<iovec, kBatch> iov{};
  std::array<Control, kBatch> control{};
  std::array<mmsghdr, kBatch> headers{};
  std::uint32_t dropped_total = 0;
  std::string out;
  out.reserve(kBatch * 48);
  while (!stop_requested) {
    for (int i = 0; i < kBatch; ++i) {
      iov[i] = iovec{&frames[i], sizeof frames[i]};
      headers[i].msg_hdr = msghdr{};
      headers[i].msg_hdr.msg_iov = &iov[i];
      headers[i].msg_hdr.msg_iovlen = 1;
      headers[i].msg_hdr.msg_control = control[i].bytes;
      headers[i].msg_hdr.msg_controllen = sizeof control[i].bytes;
    }
    const int n = ::recvmmsg(s, headers.data(), kBatch, MSG_WAITFORONE, nullptr);
    if (n < 0) {
      if (errno == EINTR) continue;
      // The interface went down (or away): keep the capture, look again shortly.
      const timespec pause{0, 10'000'000};
      ::nanosleep(&pause, nullptr);
      continue;
    }
    out.clear();
    for (int i = 0; i < n; ++i) {
      timespec stamp{};
      for (cmsghdr* c = CMSG_FIRSTHDR(&headers[i].msg_hdr); c != nullptr;
           c = CMSG_NXTHDR(&headers[i].msg_hdr, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SCM_TIMESTAMPNS) std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
        if (c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t total = 0;
          std::memcpy(&total, CMSG_DATA(c), sizeof total);
          if (total != dropped_total) {
            char line[160];
            std::snprintf(line, sizeof line,
                          "DROPCOUNT: dropped %u CAN frame(s) on '%s' socket (total drops %u)\n",
                          total - dropped_total, iface, total);
            out += line;
            dropped_total = total;
          }
        }
      }
      if (headers[i].msg_len == sizeof(can_frame)) put_frame(out, stamp, iface, frames[i]);
    }
    if (!write_all(out)) return 1;
  }
  return 0;
}
