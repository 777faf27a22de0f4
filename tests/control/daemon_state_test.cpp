#include "bytewrist/control/daemon_state.hpp"

#include <gtest/gtest.h>

namespace bytewrist::control {
namespace {

TEST(DaemonState, AcceptsEnableOnlyWhenReady) {
  EXPECT_EQ(judge(DaemonState::ready, Request::enable), Verdict::accepted);
  EXPECT_EQ(judge(DaemonState::enabled, Request::enable), Verdict::already);
  EXPECT_EQ(judge(DaemonState::starting, Request::enable), Verdict::refused);
}

TEST(DaemonState, RefusesEnableWhileAFaultIsLatched) {
  EXPECT_EQ(judge(DaemonState::fault, Request::enable), Verdict::refused);
  EXPECT_NE(refusal_reason(DaemonState::fault, Request::enable).find("clear_fault"),
            std::string_view::npos);
}

TEST(DaemonState, RefusesSetpointsWhileAFaultIsLatched) {
  EXPECT_EQ(judge(DaemonState::fault, Request::set), Verdict::refused);
}

TEST(DaemonState, AcceptsSetpointsWhenReadyOrEnabled) {
  EXPECT_EQ(judge(DaemonState::ready, Request::set), Verdict::accepted);
  EXPECT_EQ(judge(DaemonState::enabling, Request::set), Verdict::accepted);
  EXPECT_EQ(judge(DaemonState::enabled, Request::set), Verdict::accepted);
}

TEST(DaemonState, AcceptsTrajectoriesOnlyWhileEnabled) {
  EXPECT_EQ(judge(DaemonState::enabled, Request::trajectory), Verdict::accepted);
  for (DaemonState s : {DaemonState::starting, DaemonState::ready, DaemonState::enabling,
                        DaemonState::fault, DaemonState::stopping, DaemonState::disabling}) {
    EXPECT_EQ(judge(s, Request::trajectory), Verdict::refused) << to_string(s);
    EXPECT_EQ(refusal_reason(s, Request::trajectory),
              "the wrist follows a trajectory only while enabled")
        << to_string(s);
  }
}

TEST(DaemonState, AcceptsDisableWhileEnablingOrEnabled) {
  EXPECT_EQ(judge(DaemonState::enabling, Request::disable), Verdict::accepted);
  EXPECT_EQ(judge(DaemonState::enabled, Request::disable), Verdict::accepted);
  EXPECT_EQ(judge(DaemonState::ready, Request::disable), Verdict::already);
}

TEST(DaemonState, RefusesEnableWhileDisablingAndSaysStopStopsAtOnce) {
  EXPECT_EQ(judge(DaemonState::disabling, Request::enable), Verdict::refused);
  EXPECT_NE(refusal_reason(DaemonState::disabling, Request::enable).find("stop"),
            std::string_view::npos);
  EXPECT_EQ(judge(DaemonState::disabling, Request::disable), Verdict::already);
}

TEST(DaemonState, AcceptsStopWhileTheWristMayMove) {
  for (DaemonState s : {DaemonState::enabling, DaemonState::enabled, DaemonState::disabling}) {
    EXPECT_EQ(judge(s, Request::stop), Verdict::accepted) << to_string(s);
    EXPECT_TRUE(may_move(s)) << to_string(s);
  }
  for (DaemonState s :
       {DaemonState::starting, DaemonState::ready, DaemonState::fault, DaemonState::stopping}) {
    EXPECT_FALSE(may_move(s)) << to_string(s);
  }
  EXPECT_EQ(judge(DaemonState::ready, Request::stop), Verdict::already);
  EXPECT_EQ(judge(DaemonState::fault, Request::stop), Verdict::already);
  EXPECT_EQ(judge(DaemonState::stopping, Request::stop), Verdict::refused);
}

TEST(DaemonState, TellsTheServiceManagerStartedOnceStartUpEndedAndStoppingWhileStopping) {
  EXPECT_FALSE(service_started(DaemonState::starting));
  for (DaemonState s : {DaemonState::ready, DaemonState::enabled, DaemonState::fault}) {
    EXPECT_TRUE(service_started(s)) << to_string(s);
    EXPECT_FALSE(service_stopping(s)) << to_string(s);
  }
  EXPECT_TRUE(service_stopping(DaemonState::stopping));
}

TEST(DaemonState, AcceptsClearFaultOnlyInFault) {
  EXPECT_EQ(judge(DaemonState::fault, Request::clear_fault), Verdict::accepted);
  EXPECT_EQ(judge(DaemonState::ready, Request::clear_fault), Verdict::already);
}

TEST(DaemonState, RefusesEverythingButShutdownWhileStopping) {
  for (Request r : {Request::enable, Request::disable, Request::clear_fault, Request::set,
                    Request::trajectory}) {
    EXPECT_EQ(judge(DaemonState::stopping, r), Verdict::refused) << to_string(r);
  }
  EXPECT_EQ(judge(DaemonState::stopping, Request::shutdown), Verdict::already);
}

TEST(DaemonState, AcceptsShutdownFromEveryOtherState) {
  for (DaemonState s : {DaemonState::starting, DaemonState::ready, DaemonState::enabling,
                        DaemonState::enabled, DaemonState::fault, DaemonState::disabling}) {
    EXPECT_EQ(judge(s, Request::shutdown), Verdict::accepted) << to_string(s);
  }
}

}  // namespace
}  // namespace bytewrist::control
