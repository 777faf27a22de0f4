// The supervisor on its own: every transition of the state table, driven cycle by cycle with
// made-up observations and injected time (no bus, no thread, no clock).
#include "bytewrist/control/supervisor.hpp"

#include <gtest/gtest.h>

namespace bytewrist::control {
namespace {

using std::chrono::milliseconds;
using Mode = robstride::MotorMode;

class SupervisorTest : public ::testing::Test {
 protected:
  static constexpr milliseconds kPeriod{2};

  SupervisorTest() : supervisor(limits(), timing()) {
    for (auto& m : motors) {
      m.seen = true;
      m.last_feedback = now;
    }
  }

  static SupervisorTiming timing() {
    SupervisorTiming t;
    t.motor_can_timeout = milliseconds(100);
    return t;
  }

  static FaultLimits limits() {
    FaultLimits l;
    l.feedback_timeout = milliseconds(20);
    l.max_misses_in_a_row = 10;
    l.max_recent_misses = 32;
    l.following_window = 0.3;
    l.following_time = milliseconds(200);
    l.temperature_warning = 80.0;
    l.temperature_fault = 100.0;
    return l;
  }

  // One cycle at the next period: the motors answered (fresh feedback) unless told otherwise.
  Decision step(std::optional<Request> request = std::nullopt, bool shutdown = false,
                std::chrono::nanoseconds stall = std::chrono::nanoseconds(0),
                std::optional<ForeignCommand> foreign = std::nullopt) {
    now += stall > kPeriod ? stall : std::chrono::nanoseconds(kPeriod);
    for (auto& m : motors) {
      if (answering) m.last_feedback = now;
    }
    CycleInputs in;
    in.now = now;
    in.motors = &motors;
    in.bus = bus;
    in.measured_ok = measured_ok;
    in.shutdown = shutdown;
    in.own_stall = stall;
    in.foreign = foreign;
    if (request) in.request = PendingRequest{*request, ++sequence};
    Decision d = supervisor.cycle(in);
    supervisor.report({now, d.drive, 3, std::nullopt, false});
    read_back(d);
    return d;
  }

  // What the drives' replies to a configure step show the next cycle, as the link keeps it: a
  // write clears the setting's read-back; a read-back confirms it unless `confirming` is false.
  void read_back(const Decision& d) {
    if (d.drive != Drive::configure) return;
    for (auto& m : motors) {
      const auto bit = static_cast<std::uint8_t>(1u << (d.setup_step % kSetupWrites));
      if (d.setup_step < kSetupWrites) {
        m.setup_confirmed &= static_cast<std::uint8_t>(~bit);
      } else if (confirming) {
        m.setup_confirmed |= bit;
      }
    }
  }

  // Steps while the enable writes and reads back the drives' setup.
  Decision past_configure(Decision d) {
    for (int i = 0; i < 20 && d.drive == Drive::configure; ++i) d = step();
    return d;
  }

  // Inputs of a cycle at `now` that the test drives by hand (sent() reported by the test).
  CycleInputs inputs_now() {
    CycleInputs in;
    in.motors = &motors;
    in.measured_ok = true;
    in.now = now;
    return in;
  }

  void set_modes(Mode mode) {
    for (auto& m : motors) m.mode = mode;
  }

  // ready → enabled, the motors following the enable.
  void enable() {
    supervisor.begin();
    const Decision d = step(Request::enable);
    ASSERT_EQ(d.state, DaemonState::enabling);
    ASSERT_EQ(past_configure(d).drive, Drive::enable);
    set_modes(Mode::run);
    ASSERT_EQ(step().state, DaemonState::enabled);
  }

  MonotonicTime now = MonotonicTime{} + std::chrono::seconds(1);
  MotorObservations motors{};
  BusHealth bus = BusHealth::ok;
  bool measured_ok = true;
  bool answering = true;
  bool confirming = true;
  std::uint64_t sequence = 0;
  Supervisor supervisor;
};

TEST_F(SupervisorTest, StartsInStartingRefusingRequestsAndSendsStopFrames) {
  const Decision d = step(Request::enable);
  EXPECT_EQ(d.state, DaemonState::starting);
  EXPECT_EQ(d.drive, Drive::stop);
  ASSERT_TRUE(d.answer.has_value());
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
}

TEST_F(SupervisorTest, BeginEntersReadyWithTheMotorsStopped) {
  supervisor.begin();
  const Decision d = step();
  EXPECT_EQ(d.state, DaemonState::ready);
  EXPECT_EQ(d.drive, Drive::stop);
}

TEST_F(SupervisorTest,
       EnableWritesAndReadsBackTheSetupSendsEnableFramesThenHoldsUntilEveryMotorRunsThenTracks) {
  supervisor.begin();
  Decision d = step(Request::enable);
  EXPECT_EQ(d.state, DaemonState::enabling);
  EXPECT_TRUE(d.entered_enabling);
  ASSERT_TRUE(d.answer.has_value());
  EXPECT_EQ(d.answer->verdict, Verdict::accepted);
  EXPECT_EQ(d.answer->sequence, sequence);
  for (int k = 0; k < 2 * kSetupWrites; ++k) {  // the writes, then the read-backs
    EXPECT_EQ(d.drive, Drive::configure);
    EXPECT_EQ(d.setup_step, k);
    d = step();
  }
  EXPECT_EQ(d.drive, Drive::enable);
  d = step();
  EXPECT_EQ(d.drive, Drive::hold);
  EXPECT_EQ(d.state, DaemonState::enabling);  // no motor in run yet
  set_modes(Mode::run);
  d = step();
  EXPECT_EQ(d.state, DaemonState::enabled);
  EXPECT_EQ(d.drive, Drive::follow);
}

TEST_F(SupervisorTest, OnlyEnabledFollowsRequestsAndOnlyAMovingWristShowsItsCommand) {
  supervisor.begin();
  Decision d = step();
  EXPECT_FALSE(d.follows_requests);
  EXPECT_FALSE(d.shows_command);
  EXPECT_TRUE(d.idle);
  d = step(Request::enable);
  EXPECT_FALSE(d.follows_requests);  // enabling holds: setpoints wait for enabled
  EXPECT_TRUE(d.shows_command);
  EXPECT_FALSE(d.idle);
  set_modes(Mode::run);
  past_configure(d);
  d = step();
  ASSERT_EQ(d.state, DaemonState::enabled);
  EXPECT_TRUE(d.follows_requests);
  EXPECT_TRUE(d.shows_command);
  bus = BusHealth::bus_off;
  d = step();
  ASSERT_EQ(d.state, DaemonState::fault);
  EXPECT_FALSE(d.follows_requests);
  EXPECT_FALSE(d.shows_command);
  EXPECT_FALSE(d.idle);  // the last command stays on record: what the wrist was sent
  const Decision standing = supervisor.standing();
  EXPECT_EQ(standing.state, DaemonState::fault);
  EXPECT_FALSE(standing.follows_requests);
}

TEST_F(SupervisorTest, RepeatsTheEnableFramesWhileTheyCouldNotBeSent) {
  supervisor.begin();
  CycleInputs in = inputs_now();
  in.request = PendingRequest{Request::enable, 1};
  Decision d = supervisor.cycle(in);
  supervisor.report({now, d.drive, 0, std::nullopt, false});
  in.request.reset();
  d = supervisor.cycle(in);
  EXPECT_EQ(d.drive, Drive::configure);  // the first write again: it did not go out
  EXPECT_EQ(d.setup_step, 0);
  for (int k = 0; k < 2 * kSetupWrites; ++k) {
    supervisor.report({now, d.drive, 3, std::nullopt, false});
    read_back(d);
    d = supervisor.cycle(in);
  }
  EXPECT_EQ(d.drive, Drive::enable);
  supervisor.report({now, d.drive, 0, std::nullopt, false});
  d = supervisor.cycle(in);
  EXPECT_EQ(d.drive, Drive::enable);
}

TEST_F(SupervisorTest, RefusesEnableWithoutAValidMeasurementNamingTheInconsistency) {
  supervisor.begin();
  measured_ok = false;
  const Decision d = step(Request::enable);
  EXPECT_EQ(d.state, DaemonState::ready);
  ASSERT_TRUE(d.answer && d.answer->cause);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
  EXPECT_EQ(d.answer->cause->kind, FaultKind::kinematic_inconsistency);
}

TEST_F(SupervisorTest, AnEnableWhileEnabledIsAlreadyDone) {
  enable();
  const Decision d = step(Request::enable);
  ASSERT_TRUE(d.answer.has_value());
  EXPECT_EQ(d.answer->verdict, Verdict::already);
  EXPECT_EQ(d.state, DaemonState::enabled);
}

TEST_F(SupervisorTest, AnEnableThatNoMotorFollowsFailsNamingTheFirstLaggard) {
  supervisor.begin();
  step(Request::enable);
  motors[0].mode = Mode::run;
  Decision d;
  for (int i = 0; i < 300 && d.state != DaemonState::fault; ++i) d = step();
  EXPECT_EQ(d.state, DaemonState::fault);
  EXPECT_TRUE(d.fault_latched);
  ASSERT_TRUE(supervisor.latch().reason());
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::enable_failed);
  EXPECT_EQ(supervisor.latch().reason()->motor, 1);
}

TEST_F(SupervisorTest, DisableWhileMovingComesToRestThenDampsThenStops) {
  enable();
  Decision d = step(Request::disable);
  EXPECT_EQ(d.state, DaemonState::disabling);
  EXPECT_EQ(d.answer->verdict, Verdict::accepted);
  EXPECT_TRUE(d.start_ramp);
  EXPECT_EQ(d.drive, Drive::ramp);
  EXPECT_FALSE(d.follows_requests);
  EXPECT_TRUE(d.shows_command);
  EXPECT_EQ(step().drive, Drive::ramp);  // not at rest yet
  supervisor.report({now, Drive::ramp, 3, std::nullopt, true});
  const MonotonicTime rested = now;
  d = step();
  EXPECT_EQ(d.drive, Drive::damp);
  while (now - rested < SupervisorTiming{}.disable_damping) {
    ASSERT_EQ(d.drive, Drive::damp);
    ASSERT_EQ(d.state, DaemonState::disabling);
    d = step();
  }
  EXPECT_EQ(d.drive, Drive::stop);
  EXPECT_EQ(d.state, DaemonState::ready);
}

TEST_F(SupervisorTest, ADisableRampThatDoesNotComeToRestInTimeDampsAnyway) {
  enable();
  step(Request::disable);
  const MonotonicTime asked = now;
  Decision d = step();
  while (d.drive == Drive::ramp) d = step();
  EXPECT_GT(now - asked, SupervisorTiming{}.stop_timeout);
  EXPECT_EQ(d.drive, Drive::damp);
}

TEST_F(SupervisorTest, DisableBeforeAnyCommandWentOutReturnsToReadyAtOnce) {
  supervisor.begin();
  step(Request::enable);  // run_mode writes: no operation frame yet
  const Decision d = step(Request::disable);
  EXPECT_EQ(d.state, DaemonState::ready);
  EXPECT_EQ(d.drive, Drive::stop);
}

TEST_F(SupervisorTest, StopStopsTheDrivesAtOnceWhileEnabledOrDisabling) {
  enable();
  Decision d = step(Request::stop);
  EXPECT_EQ(d.state, DaemonState::ready);
  EXPECT_EQ(d.drive, Drive::stop);
  EXPECT_EQ(d.answer->verdict, Verdict::accepted);
  enable();
  step(Request::disable);
  d = step(Request::stop);
  EXPECT_EQ(d.state, DaemonState::ready);
  EXPECT_EQ(d.drive, Drive::stop);
}

TEST_F(SupervisorTest, EnableIsRefusedWhileDisabling) {
  enable();
  step(Request::disable);
  const Decision d = step(Request::enable);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
  EXPECT_EQ(d.state, DaemonState::disabling);
}

TEST_F(SupervisorTest, AFaultWhileDisablingLatchesAndDamps) {
  enable();
  step(Request::disable);
  motors[2].status_faults = 0x01;
  const Decision d = step();
  EXPECT_EQ(d.state, DaemonState::fault);
  EXPECT_TRUE(d.fault_latched);
  EXPECT_EQ(d.drive, Drive::damp);
}

TEST_F(SupervisorTest, AMotorLeavingRunModeWhileDisablingIsAFault) {
  enable();
  step(Request::disable);
  motors[0].mode = Mode::reset;
  const Decision d = step();
  EXPECT_EQ(d.state, DaemonState::fault);
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::left_run_mode);
}

TEST_F(SupervisorTest, AFaultWhileMovingDampsForTheDampingTimeThenStops) {
  enable();
  motors[1].status_faults = 0x01;
  Decision d = step();
  EXPECT_EQ(d.state, DaemonState::fault);
  EXPECT_TRUE(d.fault_latched);
  EXPECT_EQ(d.drive, Drive::damp);
  const MonotonicTime latched = now;
  while (now - latched < SupervisorTiming{}.damping) {
    EXPECT_EQ(d.drive, Drive::damp);
    d = step();
  }
  EXPECT_EQ(d.drive, Drive::stop);
  EXPECT_FALSE(d.fault_latched);  // only the cycle that latched says so
}

TEST_F(SupervisorTest, ASilentMotorInReadyLatchesAndStopsAtOnce) {
  supervisor.begin();
  answering = false;
  Decision d;
  for (int i = 0; i < 20 && d.state != DaemonState::fault; ++i) d = step();
  EXPECT_EQ(d.state, DaemonState::fault);
  EXPECT_EQ(d.drive, Drive::stop);
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::motor_silent);
}

TEST_F(SupervisorTest, AMotorLeavingRunModeWhileEnabledLatchesLeftRunMode) {
  enable();
  motors[2].mode = Mode::reset;
  EXPECT_EQ(step().state, DaemonState::fault);
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::left_run_mode);
  EXPECT_EQ(supervisor.latch().reason()->motor, 2);
}

TEST_F(SupervisorTest, AMotorThatDoesNotFollowItsCommandWhileEnabledLatchesFollowingError) {
  enable();
  motors[1].commanded = true;
  motors[1].command = 1.0;  // the motor stays at 0
  for (int i = 0; i <= 100; ++i) ASSERT_EQ(step().state, DaemonState::enabled) << i;  // 200 ms
  EXPECT_EQ(step().state, DaemonState::fault);
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::following_error);
  EXPECT_EQ(supervisor.latch().reason()->motor, 1);
  EXPECT_EQ(supervisor.latch().reason()->bits, 1000u);  // 1 rad, in mrad
}

TEST_F(SupervisorTest, AFollowingErrorBuiltUpBeforeTheEnableIsNotCounted) {
  supervisor.begin();
  motors[0].commanded = true;
  motors[0].command = 1.0;
  for (int i = 0; i < 200; ++i) step();  // ready: nothing is followed
  const Decision d = step(Request::enable);
  ASSERT_EQ(d.state, DaemonState::enabling);
  set_modes(Mode::run);
  past_configure(d);
  ASSERT_EQ(step().state, DaemonState::enabled);
  EXPECT_EQ(step().state, DaemonState::enabled);  // the window's clock starts now
}

TEST_F(SupervisorTest, AMotorAtTheFaultTemperatureOnThreeRepliesWhileEnabledLatchesAndDamps) {
  enable();
  motors[1].temperature = 100.0;  // exactly the threshold
  for (int k = 1; k < kHotReplies; ++k) ASSERT_EQ(step().state, DaemonState::enabled) << k;
  const Decision d = step();
  EXPECT_EQ(d.state, DaemonState::fault);
  EXPECT_TRUE(d.fault_latched);
  EXPECT_EQ(d.drive, Drive::damp);  // moving: as for every motor fault, damping, then stop
  const FaultReason reason = *supervisor.latch().reason();
  EXPECT_EQ(reason.kind, FaultKind::motor_overheated);
  EXPECT_EQ(reason.motor, 1);
  EXPECT_EQ(reason.describe({1, 2, 3}),
            "motor_overheated: motor 2 (id 2) at 100.0 °C, at or above limits.temperature_fault "
            "100 °C: let it cool below it (less load or duty, more airflow), then clear_fault");
}

TEST_F(SupervisorTest, HotRepliesOneShortOfThreeOrBelowTheFaultTemperatureNeverLatch) {
  enable();
  for (int round = 0; round < 20; ++round) {
    motors[0].temperature = 130.0;
    for (int k = 1; k < kHotReplies; ++k) ASSERT_EQ(step().state, DaemonState::enabled) << round;
    motors[0].temperature = 99.9;
    for (int k = 0; k < 10; ++k) ASSERT_EQ(step().state, DaemonState::enabled) << round;
  }
  EXPECT_TRUE(supervisor.temperature_warning(0));
  EXPECT_FALSE(supervisor.temperature_warning(1));
}

TEST_F(SupervisorTest, AHotMotorAtRestLatchesNothingButItsEnableIsRefusedWithTheReason) {
  supervisor.begin();
  motors[2].temperature = 101.5;
  for (int i = 0; i < 10; ++i) ASSERT_EQ(step().state, DaemonState::ready) << i;
  Decision d = step(Request::enable);
  EXPECT_EQ(d.state, DaemonState::ready);
  ASSERT_TRUE(d.answer && d.answer->cause);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
  EXPECT_EQ(d.answer->cause->describe({1, 2, 3}),
            "motor_overheated: motor 3 (id 3) at 101.5 °C, at or above limits.temperature_fault "
            "100 °C: let it cool below it (less load or duty, more airflow), then clear_fault");
  EXPECT_FALSE(supervisor.latch().latched());
  motors[2].temperature = 99.5;
  d = step(Request::enable);
  ASSERT_TRUE(d.answer);
  EXPECT_EQ(d.answer->verdict, Verdict::accepted);
}

TEST_F(SupervisorTest, ClearFaultIsRefusedWhileTheOverheatedMotorIsStillAtTheFaultTemperature) {
  enable();
  motors[0].temperature = 105.0;
  for (int k = 0; k < kHotReplies; ++k) step();
  ASSERT_EQ(supervisor.latch().reason()->kind, FaultKind::motor_overheated);
  for (int i = 0; i < 60; ++i) step();  // past the damping
  step(Request::clear_fault);
  Decision d;
  for (int i = 0; i < 3; ++i) d = step();
  ASSERT_TRUE(d.answer && d.answer->cause);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
  EXPECT_EQ(d.answer->cause->kind, FaultKind::motor_overheated);
  motors[0].temperature = 95.0;
  step(Request::clear_fault);
  for (int i = 0; i < 3; ++i) d = step();
  ASSERT_TRUE(d.answer);
  EXPECT_EQ(d.answer->verdict, Verdict::accepted);
  EXPECT_EQ(d.state, DaemonState::ready);
}

TEST_F(SupervisorTest, AnotherControllersCommandWhileEnabledLatchesForeignCommander) {
  enable();
  const Decision d =
      step(std::nullopt, false, std::chrono::nanoseconds(0), ForeignCommand{1, 0x017FFF02});
  EXPECT_EQ(d.state, DaemonState::fault);
  EXPECT_TRUE(d.fault_latched);
  const FaultReason reason = *supervisor.latch().reason();
  EXPECT_EQ(reason.kind, FaultKind::foreign_commander);
  EXPECT_EQ(reason.motor, 1);
  EXPECT_EQ(reason.describe({1, 2, 3}),
            "foreign_commander: motor 2 (id 2): frame 0x017FFF02 (type 1) came from another "
            "controller on the bus: make sure nothing else commands this wrist's motors (another "
            "daemon, a bus verb with --force, the maker's tool)");
}

TEST_F(SupervisorTest, AnotherControllersCommandWhileReadyRefusesAnEnableForTwoSeconds) {
  supervisor.begin();
  EXPECT_EQ(
      step(std::nullopt, false, std::chrono::nanoseconds(0), ForeignCommand{2, 0x0300FE03}).state,
      DaemonState::ready);               // nothing moves: no fault
  for (int i = 0; i < 900; ++i) step();  // 1.8 s
  const Decision refused = step(Request::enable);
  ASSERT_TRUE(refused.answer);
  EXPECT_EQ(refused.answer->verdict, Verdict::refused);
  ASSERT_TRUE(refused.answer->cause);
  EXPECT_EQ(refused.answer->cause->kind, FaultKind::foreign_commander);
  EXPECT_EQ(refused.answer->cause->motor, 2);
  EXPECT_EQ(refused.state, DaemonState::ready);
  for (int i = 0; i < 100; ++i) step();  // 2 s after it
  EXPECT_EQ(step(Request::enable).state, DaemonState::enabling);
}

TEST_F(SupervisorTest, AnInvalidMeasurementWhileEnabledLatchesAKinematicInconsistency) {
  enable();
  measured_ok = false;
  EXPECT_EQ(step().state, DaemonState::fault);
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::kinematic_inconsistency);
}

TEST_F(SupervisorTest, ClearFaultSendsClearingStopFramesOnceAndAnswersWhenTheCauseIsGone) {
  enable();
  motors[0].status_faults = 0x01;
  step();
  motors[0].status_faults = 0;
  for (int i = 0; i < 60; ++i) step();  // past the damping
  Decision d = step(Request::clear_fault);
  EXPECT_FALSE(d.answer.has_value());
  EXPECT_TRUE(d.forget_fault_words);
  EXPECT_EQ(d.drive, Drive::stop_clearing);
  d = step();
  EXPECT_EQ(d.drive, Drive::stop);
  EXPECT_FALSE(d.answer.has_value());
  step();
  d = step();
  ASSERT_TRUE(d.answer.has_value());
  EXPECT_EQ(d.answer->verdict, Verdict::accepted);
  EXPECT_EQ(d.answer->sequence, sequence);  // the clear_fault's own
  EXPECT_EQ(d.state, DaemonState::ready);
  EXPECT_FALSE(supervisor.latch().latched());
}

TEST_F(SupervisorTest, ClearFaultIsRefusedWithTheCauseWhileItIsStillPresent) {
  supervisor.begin();
  motors[2].status_faults = 0x01;
  step();
  step(Request::clear_fault);
  Decision d;
  for (int i = 0; i < 3; ++i) d = step();
  ASSERT_TRUE(d.answer && d.answer->cause);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
  EXPECT_EQ(d.answer->cause->motor, 2);
  EXPECT_EQ(d.state, DaemonState::fault);
}

TEST_F(SupervisorTest, RefusesEnableWhileAFaultIsLatched) {
  supervisor.begin();
  motors[0].status_faults = 0x01;
  step();
  const Decision d = step(Request::enable);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
  EXPECT_EQ(d.state, DaemonState::fault);
}

TEST_F(SupervisorTest, AShutdownWhileMovingRampsToRestThenStopsAndFinishesCleanly) {
  enable();
  step();
  Decision d = step(std::nullopt, true);
  EXPECT_EQ(d.state, DaemonState::stopping);
  EXPECT_TRUE(d.start_ramp);
  EXPECT_EQ(d.drive, Drive::ramp);
  supervisor.report({now, Drive::ramp, 0, std::nullopt, true});
  set_modes(Mode::reset);
  for (int i = 0; i < 3; ++i) {
    d = step();
    EXPECT_EQ(d.drive, Drive::stop);
  }
  EXPECT_TRUE(supervisor.finished());
  EXPECT_TRUE(supervisor.stopped_cleanly());
}

TEST_F(SupervisorTest, AShutdownWithAMotorStillInRunGivesUpAfterTheStopTimeoutUncleanly) {
  enable();
  step(std::nullopt, true);
  supervisor.report({now, Drive::ramp, 0, std::nullopt, true});
  motors[0].mode = Mode::reset;
  motors[1].mode = Mode::reset;  // motor 3 never confirms
  const MonotonicTime asked = now;
  while (!supervisor.finished() && now - asked < std::chrono::seconds(3)) step();
  EXPECT_TRUE(supervisor.finished());
  EXPECT_FALSE(supervisor.stopped_cleanly());
  EXPECT_GT(now - asked, SupervisorTiming{}.stop_timeout);
}

TEST_F(SupervisorTest, AShutdownFromReadyStopsWithoutARamp) {
  supervisor.begin();
  const Decision d = step(std::nullopt, true);
  EXPECT_EQ(d.state, DaemonState::stopping);
  EXPECT_FALSE(d.start_ramp);
  EXPECT_EQ(d.drive, Drive::stop);
}

TEST_F(SupervisorTest, AShutdownDuringAFaultStopsWithoutARamp) {
  enable();
  motors[0].status_faults = 0x01;
  step();
  const Decision d = step(std::nullopt, true);
  EXPECT_EQ(d.state, DaemonState::stopping);
  EXPECT_FALSE(d.start_ramp);
}

TEST_F(SupervisorTest, RefusesClientRequestsWhileStopping) {
  supervisor.begin();
  step(std::nullopt, true);
  for (Request r : {Request::enable, Request::disable, Request::clear_fault}) {
    const Decision d = step(r, true);  // the signal thread keeps asking too
    ASSERT_TRUE(d.answer.has_value());
    EXPECT_EQ(d.answer->verdict, Verdict::refused) << to_string(r);
    EXPECT_EQ(d.state, DaemonState::stopping);
  }
}

TEST_F(SupervisorTest, AFailedCommandWhileEnabledLatchesTheCommandGuard) {
  enable();
  EXPECT_TRUE(supervisor.report({now, Drive::stop, 0, 1, false}));
  EXPECT_EQ(supervisor.state(), DaemonState::fault);
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::command_guard);
  EXPECT_EQ(step().drive, Drive::damp);
}

TEST_F(SupervisorTest, AFailedCommandDuringTheShutdownRampEndsTheRampWithoutAFault) {
  enable();
  step(std::nullopt, true);
  EXPECT_FALSE(supervisor.report({now, Drive::stop, 0, 0, false}));
  EXPECT_EQ(supervisor.state(), DaemonState::stopping);
  EXPECT_EQ(step().drive, Drive::stop);
}

TEST_F(SupervisorTest, TheBusGoingOffLatchesBusOffInEveryPolledState) {
  supervisor.begin();
  bus = BusHealth::bus_off;
  EXPECT_EQ(step().state, DaemonState::fault);
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::bus_off);
}

TEST_F(SupervisorTest, ALoopStallPastTheMotorsCanTimeoutWhileMovingLatchesLoopStalled) {
  enable();
  const Decision d = step(std::nullopt, false, milliseconds(130));
  EXPECT_EQ(d.state, DaemonState::fault);
  ASSERT_TRUE(supervisor.latch().reason());
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::loop_stalled);
  EXPECT_EQ(supervisor.latch().reason()->bits, 130u);
  EXPECT_NE(supervisor.latch().reason()->describe({1, 2, 3}).find("130 ms"), std::string::npos);
}

TEST_F(SupervisorTest, AShorterLoopStallIsNoFault) {
  enable();
  EXPECT_EQ(step(std::nullopt, false, milliseconds(60)).state, DaemonState::enabled);
}

TEST_F(SupervisorTest, ALoopStallWhileReadyIsNoFault) {
  supervisor.begin();
  EXPECT_EQ(step(std::nullopt, false, milliseconds(300)).state, DaemonState::ready);
}

TEST_F(SupervisorTest, AnEnableTakenAfterALongStallIsNoLoopStall) {
  supervisor.begin();
  const Decision d = step(Request::enable, false, milliseconds(130));
  EXPECT_EQ(d.state, DaemonState::enabling);
  EXPECT_FALSE(supervisor.latch().latched());
}

TEST_F(SupervisorTest, AStallBeforeTheEnableFramesWentOutIsNoLoopStall) {
  supervisor.begin();
  CycleInputs in = inputs_now();
  in.request = PendingRequest{Request::enable, 1};
  supervisor.report({now, supervisor.cycle(in).drive, 0, std::nullopt,
                     false});  // the enable frames did not go out
  in.request.reset();
  in.now += milliseconds(130);
  in.own_stall = milliseconds(130);
  for (auto& m : motors) m.last_feedback = in.now;  // the loop discounts its stall from the ages
  EXPECT_EQ(supervisor.cycle(in).state, DaemonState::enabling);
  EXPECT_FALSE(supervisor.latch().latched());
}

TEST_F(SupervisorTest, ACommandThatReachedOnlySomeMotorsStillDampsOnAFault) {
  enable();
  CycleInputs in = inputs_now();
  in.now += kPeriod;
  supervisor.report({now, supervisor.cycle(in).drive, 1, std::nullopt,
                     false});  // the track frames reached motor 1 only
  motors[0].status_faults = 0x01;
  in.now += kPeriod;
  EXPECT_EQ(supervisor.cycle(in).drive, Drive::damp);
}

TEST_F(SupervisorTest, AShutdownDuringAClearFaultAnswersTheClear) {
  supervisor.begin();
  motors[0].status_faults = 0x01;
  step();
  step(Request::clear_fault);
  const std::uint64_t clear = sequence;
  const Decision d = step(std::nullopt, true);
  EXPECT_EQ(d.state, DaemonState::stopping);
  ASSERT_TRUE(d.answer.has_value());
  EXPECT_EQ(d.answer->sequence, clear);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
}

}  // namespace
// Restarts: a drive's canTimeout read back changed (it lost its RAM with its power).
class RestartTest : public SupervisorTest {
 protected:
  static constexpr auto kWatchdog = std::uint8_t{1} << robstride::kCanTimeoutSetting;

  void restart(int motor, double position) {
    motors[motor].mode = Mode::reset;
    motors[motor].position = position;
    motors[motor].setup_contradicted |= kWatchdog;
    motors[motor].setup_confirmed &= static_cast<std::uint8_t>(~kWatchdog);
  }

  // clear_fault, answered.
  Answer clear() {
    Decision d = step(Request::clear_fault);
    for (int i = 0; i < 10 && !d.answer; ++i) d = step();
    return *d.answer;
  }

  // A fresh supervisor with motor 2's zero stored.
  void store_zero_of_motor_2() {
    SupervisorTiming t = timing();
    t.zero_stored[1] = true;
    supervisor = Supervisor(limits(), t);
  }
};

TEST_F(RestartTest, ReadyProbesTheDrivesWatchdogEveryTenthCycleOfStopFrames) {
  supervisor.begin();
  int probes = 0, stops = 0;
  for (int i = 0; i < 10 * kProbeEvery; ++i) {
    const Drive drive = step().drive;
    probes += drive == Drive::probe;
    stops += drive == Drive::stop;
  }
  EXPECT_EQ(probes, 10);
  EXPECT_EQ(stops, 90);
}

TEST_F(RestartTest, AChangedWatchdogReadBackWhileReadyLatchesMotorRestartedNamingTheMotor) {
  supervisor.begin();
  step();
  restart(2, 0.0);
  const Decision d = step();
  EXPECT_TRUE(d.fault_latched);
  ASSERT_TRUE(supervisor.latch().reason());
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::motor_restarted);
  EXPECT_EQ(supervisor.latch().reason()->motor, 2);
}

TEST_F(RestartTest, ARestartReplacesTheLeftRunModeItCausedWhileEnabled) {
  enable();
  motors[1].mode = Mode::reset;  // the first sign: its reply in reset
  step();
  ASSERT_EQ(supervisor.latch().reason()->kind, FaultKind::left_run_mode);
  for (int i = 0; i < 3 * kProbeEvery; ++i) step();  // past the damping: probes
  restart(1, 0.5);
  step();
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::motor_restarted);
  EXPECT_EQ(supervisor.latch().reason()->motor, 1);
  EXPECT_EQ(supervisor.state(), DaemonState::fault);
}

TEST_F(RestartTest, AfterARestartAnEnableIsRefusedWhenTheZeroIsNotStored) {
  enable();
  restart(1, 0.0);
  step();
  ASSERT_EQ(clear().verdict, Verdict::accepted);  // the drive answers: nothing wrong now
  const Decision d = step(Request::enable);
  ASSERT_TRUE(d.answer && d.answer->cause);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
  EXPECT_EQ(d.answer->cause->kind, FaultKind::motor_restarted);
  EXPECT_EQ(d.answer->cause->motor, 1);
  EXPECT_EQ(d.answer->cause->bits, restart_bits(RestartSign::zero_not_stored));
  EXPECT_EQ(d.state, DaemonState::ready);
  EXPECT_EQ(step(Request::enable).answer->verdict, Verdict::refused);  // until a restart
}

TEST_F(RestartTest, AStoredZeroIsTrustedAfterARestartOnlyNearTheLastKnownPosition) {
  store_zero_of_motor_2();
  motors[1].position = 0.4;
  enable();
  step();
  restart(1, 0.4 + 2 * kZeroTrustWindow);  // its position jumped
  step();
  ASSERT_EQ(clear().verdict, Verdict::accepted);
  Decision d = step(Request::enable);
  ASSERT_TRUE(d.answer && d.answer->cause);
  EXPECT_EQ(d.answer->verdict, Verdict::refused);
  EXPECT_EQ(d.answer->cause->bits & 0xFF, restart_bits(RestartSign::zero_moved));
  EXPECT_EQ(d.answer->cause->bits >> 8, 200u);  // mrad

  motors[1].position = 0.4 + kZeroTrustWindow / 2;  // back near where it was
  d = step(Request::enable);
  EXPECT_EQ(d.answer->verdict, Verdict::accepted);
  EXPECT_EQ(d.drive, Drive::configure);  // its watchdog written again first
}

TEST_F(RestartTest, ThePositionAtAProbeTheDriveConfirmedIsTheLastKnownOne) {
  store_zero_of_motor_2();
  supervisor.begin();
  motors[1].position = 1.0;
  Decision d = step();
  while (d.drive != Drive::probe) d = step();
  ++motors[1].watchdog_confirmations;  // the probe's read-back: not restarted at 1.0
  motors[1].position = 2.0;  // a jump below the tracker's notice, read before the next probe
  step();
  restart(1, 2.0);
  step();
  ASSERT_EQ(clear().verdict, Verdict::accepted);
  d = step(Request::enable);
  ASSERT_TRUE(d.answer && d.answer->cause);
  EXPECT_EQ(d.answer->cause->bits >> 8, 1000u);  // 1 rad from the probe's 1.0
}

TEST_F(RestartTest, ASetupThatDoesNotReadBackFailsTheEnableNamingTheMotorAndTheSetting) {
  supervisor.begin();
  confirming = false;
  Decision d = step(Request::enable);
  for (int i = 0; i < 400 && d.state == DaemonState::enabling; ++i) {
    EXPECT_EQ(d.drive, Drive::configure);  // never an enable frame
    d = step();
  }
  ASSERT_TRUE(supervisor.latch().reason());
  EXPECT_EQ(supervisor.latch().reason()->kind, FaultKind::enable_failed);
  EXPECT_EQ(supervisor.latch().reason()->motor, 0);
  EXPECT_EQ(supervisor.latch().reason()->bits, 1u);  // DriveSetup[0]: run_mode
}

TEST_F(RestartTest, ARestartLatchedAfterAnotherFaultDoesNotHideItsOwnNextRestart) {
  enable();
  restart(0, 0.0);
  step();
  restart(2, 0.0);  // a second drive, while the first restart is latched
  step();
  ASSERT_EQ(clear().verdict, Verdict::accepted);
  const Decision d = step(Request::enable);
  ASSERT_TRUE(d.answer && d.answer->cause);
  EXPECT_EQ(d.answer->cause->motor, 0);  // both refuse; the first in stage order says so
}

}  // namespace bytewrist::control
