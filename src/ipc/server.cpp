#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <ctime>
#include <exception>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <vector>

#include "bytewrist/ipc/server.hpp"
#include "bytewrist/rt/clock.hpp"
#include "bytewrist/rt/thread_name.hpp"
#include "unix_listener.hpp"

namespace bytewrist::ipc {
namespace {

struct Connection {
  int fd = -1;
  std::string in;
  std::string out;
  bool closing = false;         // no more input; close once `out` is sent
  bool writable_armed = false;  // EPOLLOUT is registered
  std::int64_t period_ns = 0;   // subscription period; 0 = not subscribed
  std::int64_t next_due_ns = 0;
  // A status fell due while `out` was still waiting for the client to read: the newest one goes
  // out once `out` has drained, instead of a backlog of old ones.
  bool status_owed = false;
};

}  // namespace

namespace {

// A trajectory may be longer than any other request: a line whose top-level "cmd" is
// "trajectory" within its first max_line bytes (clients put "cmd" first) may grow to
// max_trajectory_line; any other line, whatever it mentions, is held to max_line.
std::size_t line_limit(const ServerOptions& options, std::string_view line) {
  if (line.size() <= options.max_line) return options.max_line;
  return names_trajectory_command(line.substr(0, options.max_line)) ? options.max_trajectory_line
                                                                    : options.max_line;
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  RequestHandler& handler;
  Listener listener;
  int epoll_fd = -1;
  int wake_fd = -1;   // eventfd: stop()
  int timer_fd = -1;  // timerfd: the next subscription deadline, absolute, monotonic
  std::int64_t timer_armed_ns = 0;
  std::unordered_map<int, Connection> connections;
  std::atomic<std::size_t> count{0};
  std::thread thread;
  std::once_flag stopped;

  Impl(ServerOptions o, RequestHandler& h) : options(std::move(o)), handler(h) {}

  void run();
  void accept_all();
  void on_readable(Connection& c);
  void on_line(Connection& c, std::string_view line);
  void answer_lines(Connection& c);
  void begin_closing(Connection& c);
  void enqueue(Connection& c, const std::string& line);  // appended to `out`; sent by flush()
  void flush(Connection& c);
  void close_connection(int fd);
  void publish_due();
  void arm_timer();
  void watch(int fd, std::uint32_t events, int op) const {
    epoll_event event{};
    event.events = events;
    event.data.fd = fd;
    ::epoll_ctl(epoll_fd, op, fd, &event);
  }
  void close_all();
};

void Server::Impl::run() {
  rt::name_this_thread("bw-socket");
  epoll_event events[64];
  bool running = true;
  while (running) {
    const int n = ::epoll_wait(epoll_fd, events, 64, -1);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < n; ++i) {
      const int fd = events[i].data.fd;
      if (fd == wake_fd) {
        running = false;
      } else if (fd == listener.fd) {
        accept_all();
      } else if (fd == timer_fd) {
        std::uint64_t expirations = 0;
        [[maybe_unused]] const auto ignored = ::read(timer_fd, &expirations, sizeof expirations);
        timer_armed_ns = 0;  // it fired: disarmed
      } else {
        const auto found = connections.find(fd);
        if (found == connections.end()) continue;
        Connection& c = found->second;
        if (events[i].events & (EPOLLIN | EPOLLHUP | EPOLLERR)) on_readable(c);
        // on_readable may have closed it.
        const auto still = connections.find(fd);
        if (still != connections.end() && (events[i].events & EPOLLOUT)) flush(still->second);
      }
    }
    if (running) {
      publish_due();
      arm_timer();
    }
  }
  close_all();
}

void Server::Impl::accept_all() {
  for (;;) {
    const int fd = ::accept4(listener.fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN, or a transient error such as EMFILE: try on the next event
    if (connections.size() >= static_cast<std::size_t>(options.max_clients)) {
      const std::string line = server_error_line(
          "too_many_clients",
          "too many clients (" + std::to_string(options.max_clients) + "); try again later");
      [[maybe_unused]] const auto sent =
          ::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      continue;
    }
    Connection& c = connections[fd];
    c.fd = fd;
    count = connections.size();
    watch(fd, EPOLLIN | EPOLLRDHUP, EPOLL_CTL_ADD);
  }
}

// One read of at most 4 KiB per connection and round of the event loop (epoll is level-triggered:
// what is left is read on the next round), its lines answered and the replies sent in one write:
// a client that floods requests gets its turn like every other, not the whole thread.
void Server::Impl::on_readable(Connection& c) {
  const int fd = c.fd;
  // A closing connection no longer listens for input: this is a hang-up or an error, it is gone.
  if (c.closing) {
    close_connection(fd);
    return;
  }
  char buffer[4096];
  ssize_t got;
  do {
    got = ::recv(fd, buffer, sizeof buffer, 0);
  } while (got < 0 && errno == EINTR);
  if (got < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK) close_connection(fd);
    return;
  }
  if (got == 0) {
    begin_closing(c);  // the client finished sending (or left): answer what it sent, then close
    return;
  }
  c.in.append(buffer, static_cast<std::size_t>(got));
  answer_lines(c);
}

void Server::Impl::answer_lines(Connection& c) {
  const int fd = c.fd;
  std::size_t start = 0;
  bool too_long = false;
  std::size_t limit = options.max_line;
  for (std::size_t newline; (newline = c.in.find('\n', start)) != std::string::npos;
       start = newline + 1) {
    const std::string_view line(c.in.data() + start, newline - start);
    limit = line_limit(options, line);
    if (line.size() > limit) {
      too_long = true;
      break;
    }
    on_line(c, line);
    if (connections.count(fd) == 0) return;  // dropped while answering
  }
  if (!too_long) {
    c.in.erase(0, start);
    limit = line_limit(options, c.in);
    too_long = c.in.size() > limit;  // no newline within the limit
  }
  if (too_long) {
    c.in.clear();
    enqueue(c, server_error_line("too_long", "request line longer than " + std::to_string(limit) +
                                                 " bytes; closing the connection"));
    if (connections.count(fd) != 0) begin_closing(c);
    return;
  }
  flush(c);
}

void Server::Impl::begin_closing(Connection& c) {
  c.closing = true;
  if (c.out.empty()) {
    close_connection(c.fd);
    return;
  }
  c.writable_armed = true;
  watch(c.fd, EPOLLOUT, EPOLL_CTL_MOD);
}

void Server::Impl::on_line(Connection& c, std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.find_first_not_of(" \t") == std::string_view::npos) return;  // blank: not a request
  const auto request = parse_request(line);
  if (!request) {
    enqueue(c, error_line(request.error()));
    return;
  }
  try {
    switch (request->command) {
      case Command::status:
        enqueue(c, status_line(handler.snapshot(), request->id));
        return;
      case Command::subscribe:
        c.period_ns = static_cast<std::int64_t>(1e9 / request->hz);
        c.next_due_ns = to_ns(rt::now());
        enqueue(c, subscribed_line(request->hz, request->id));
        return;
      default:
        enqueue(c, reply_line(handler.handle(*request), request->id));
        return;
    }
  } catch (const std::exception& e) {
    // A handler failure is this request's problem, never the server's.
    enqueue(c, reply_line(Reply::refused(std::string("internal error: ") + e.what()), request->id));
  }
}

void Server::Impl::enqueue(Connection& c, const std::string& line) {
  if (c.out.size() + line.size() > options.max_output) {
    close_connection(c.fd);  // it does not read: it may not hold up the server or anyone else
    return;
  }
  c.out += line;
}

void Server::Impl::flush(Connection& c) {
  const int fd = c.fd;
  std::size_t sent_total = 0;
  while (sent_total < c.out.size()) {
    const ssize_t sent = ::send(fd, c.out.data() + sent_total, c.out.size() - sent_total,
                                MSG_NOSIGNAL | MSG_DONTWAIT);
    if (sent < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      close_connection(fd);
      return;
    }
    sent_total += static_cast<std::size_t>(sent);
  }
  c.out.erase(0, sent_total);
  if (c.out.empty() && c.closing) {
    close_connection(fd);
    return;
  }
  if (c.out.empty() && c.status_owed) {
    c.status_owed = false;
    c.out = status_line(handler.snapshot(), "");
    flush(c);
    return;
  }
  const bool want_writable = !c.out.empty();
  if (want_writable != c.writable_armed) {
    c.writable_armed = want_writable;
    watch(fd, (c.closing ? 0u : EPOLLIN | EPOLLRDHUP) | (want_writable ? EPOLLOUT : 0u),
          EPOLL_CTL_MOD);
  }
}

void Server::Impl::close_connection(int fd) {
  ::epoll_ctl(epoll_fd, EPOLL_CTL_DEL, fd, nullptr);
  ::close(fd);
  connections.erase(fd);
  count = connections.size();
}

void Server::Impl::publish_due() {
  const std::int64_t now = to_ns(rt::now());
  std::string line;  // one snapshot per tick, shared by every subscriber due
  std::vector<int> due;
  for (auto& [fd, c] : connections) {
    if (c.period_ns > 0 && !c.closing && c.next_due_ns <= now) due.push_back(fd);
  }
  for (int fd : due) {
    const auto found = connections.find(fd);
    if (found == connections.end()) continue;
    Connection& c = found->second;
    // Absolute deadlines; after a stall skip the missed ones instead of sending a burst.
    c.next_due_ns += c.period_ns;
    if (c.next_due_ns <= now) c.next_due_ns = now + c.period_ns;
    // A client that has not read what it was sent gets no write into its full socket, and no
    // backlog: it is owed the newest status, sent when it has read the rest.
    if (!c.out.empty()) {
      c.status_owed = true;
      continue;
    }
    if (line.empty()) line = status_line(handler.snapshot(), "");
    c.out = line;
    flush(c);
  }
}

void Server::Impl::arm_timer() {
  std::int64_t earliest = 0;
  for (const auto& [fd, c] : connections) {
    if (c.period_ns > 0 && !c.closing && (earliest == 0 || c.next_due_ns < earliest)) {
      earliest = c.next_due_ns;
    }
  }
  if (earliest == timer_armed_ns) return;  // armed for that already
  timer_armed_ns = earliest;
  itimerspec spec{};
  if (earliest != 0) {
    spec.it_value.tv_sec = earliest / 1'000'000'000;
    spec.it_value.tv_nsec = earliest % 1'000'000'000;
    if (spec.it_value.tv_sec == 0 && spec.it_value.tv_nsec == 0) spec.it_value.tv_nsec = 1;
  }
  ::timerfd_settime(timer_fd, TFD_TIMER_ABSTIME, &spec, nullptr);  // zero disarms
}

void Server::Impl::close_all() {
  std::vector<int> fds;
  for (const auto& [fd, c] : connections) fds.push_back(fd);
  for (int fd : fds) close_connection(fd);
}

Expected<std::unique_ptr<Server>, ServerError> Server::start(ServerOptions options,
                                                             RequestHandler& handler) {
  auto impl = std::make_unique<Impl>(std::move(options), handler);
  auto listener = open_listener(impl->options);
  if (!listener) return unexpected(listener.error());
  impl->listener = *listener;
  impl->epoll_fd = ::epoll_create1(EPOLL_CLOEXEC);
  impl->wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  impl->timer_fd = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (impl->epoll_fd < 0 || impl->wake_fd < 0 || impl->timer_fd < 0) {
    const int error = errno;
    for (int fd : {impl->epoll_fd, impl->wake_fd, impl->timer_fd, impl->listener.fd}) {
      if (fd >= 0) ::close(fd);
    }
    ::unlink(impl->options.path.c_str());
    return unexpected(ServerError{.code = ServerErrc::kSystemCall,
                                  .step = "cannot set up the server's event loop",
                                  .sys_errno = error});
  }
  impl->watch(impl->listener.fd, EPOLLIN, EPOLL_CTL_ADD);
  impl->watch(impl->wake_fd, EPOLLIN, EPOLL_CTL_ADD);
  impl->watch(impl->timer_fd, EPOLLIN, EPOLL_CTL_ADD);
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->run(); });
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() {
  stop();
}

void Server::stop() {
  std::call_once(impl_->stopped, [this] {
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto written = ::write(impl_->wake_fd, &one, sizeof one);
    if (impl_->thread.joinable()) impl_->thread.join();
    for (int fd : {impl_->epoll_fd, impl_->wake_fd, impl_->timer_fd, impl_->listener.fd}) {
      if (fd >= 0) ::close(fd);
    }
    // Remove the socket file only if it is still ours (a newer daemon may have taken the path).
    struct stat info {};
    if (::stat(impl_->options.path.c_str(), &info) == 0 && info.st_ino == impl_->listener.inode) {
      ::unlink(impl_->options.path.c_str());
    }
  });
}

std::size_t Server::client_count() const {
  return impl_->count.load();
}

}  // namespace bytewrist::ipc
