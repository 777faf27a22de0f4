// SIGTERM and SIGINT, the signals that ask a bytewrist program to stop (systemd's stop, Ctrl-C),
// in one place for every program: bytewristd blocks them and takes them with sigtimedwait;
// bytewristctl and bytewrist-emu catch them into a flag and finish what they were doing.
#pragma once

#include <signal.h>

#include <csignal>

namespace bytewrist::rt {

// The set of SIGTERM and SIGINT.
sigset_t stop_signals() noexcept;

// While it lives, SIGTERM and SIGINT set flag() to their number instead of ending the process,
// without SA_RESTART (a blocking call they interrupt returns EINTR); the handlers before it are
// back at its end. One at a time: there is one flag, cleared when a catcher is made.
class StopSignalCatcher {
 public:
  StopSignalCatcher() noexcept;
  ~StopSignalCatcher();
  StopSignalCatcher(const StopSignalCatcher&) = delete;
  StopSignalCatcher& operator=(const StopSignalCatcher&) = delete;

  bool caught() const noexcept { return flag() != 0; }
  // The signal caught (0 = none yet), for a loop that polls it.
  static const volatile std::sig_atomic_t& flag() noexcept;

 private:
  struct sigaction previous_term_ {};
  struct sigaction previous_int_ {};
};

}  // namespace bytewrist::rt
