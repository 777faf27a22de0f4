#include "bytewrist/rt/stop_signals.hpp"

namespace bytewrist::rt {

namespace {

volatile std::sig_atomic_t caught_signal = 0;

void note_stop_signal(int signal_number) {
  caught_signal = signal_number;
}

}  // namespace

sigset_t stop_signals() noexcept {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

StopSignalCatcher::StopSignalCatcher() noexcept {
  caught_signal = 0;
  struct sigaction action {};
  action.sa_handler = note_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, &previous_term_);
  sigaction(SIGINT, &action, &previous_int_);
}

StopSignalCatcher::~StopSignalCatcher() {
  sigaction(SIGTERM, &previous_term_, nullptr);
  sigaction(SIGINT, &previous_int_, nullptr);
}

const volatile std::sig_atomic_t& StopSignalCatcher::flag() noexcept {
  return caught_signal;
}

}  // namespace bytewrist::rt
