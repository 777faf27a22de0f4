// SIGTERM and SIGINT caught into a flag while a catcher lives, and handed back after it.
#include "bytewrist/rt/stop_signals.hpp"

#include <gtest/gtest.h>

namespace bytewrist::rt {
namespace {

void ignored(int) {}

sighandler_t handler_of(int signal_number) {
  struct sigaction now {};
  sigaction(signal_number, nullptr, &now);
  return now.sa_handler;
}

TEST(StopSignals, AreSigtermAndSigintOnly) {
  const sigset_t set = stop_signals();
  EXPECT_TRUE(sigismember(&set, SIGTERM));
  EXPECT_TRUE(sigismember(&set, SIGINT));
  EXPECT_FALSE(sigismember(&set, SIGHUP));
  EXPECT_FALSE(sigismember(&set, SIGUSR1));
}

TEST(StopSignalCatcher, TurnsEitherSignalIntoItsFlag) {
  for (int signal_number : {SIGTERM, SIGINT}) {
    const StopSignalCatcher catcher;
    EXPECT_FALSE(catcher.caught());
    ASSERT_EQ(raise(signal_number), 0);  // the process lives on
    EXPECT_TRUE(catcher.caught());
    EXPECT_EQ(StopSignalCatcher::flag(), signal_number);
  }
}

TEST(StopSignalCatcher, GivesTheHandlersBeforeItBackAtItsEnd) {
  struct sigaction own {};
  own.sa_handler = ignored;
  struct sigaction term_before {
  }, int_before{};
  sigaction(SIGTERM, &own, &term_before);
  sigaction(SIGINT, &own, &int_before);
  { const StopSignalCatcher catcher; }
  EXPECT_EQ(handler_of(SIGTERM), &ignored);
  EXPECT_EQ(handler_of(SIGINT), &ignored);
  sigaction(SIGTERM, &term_before, nullptr);
  sigaction(SIGINT, &int_before, nullptr);
}

}  // namespace
}  // namespace bytewrist::rt
