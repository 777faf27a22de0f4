// The socket side's answers over a snapshot written by the test (no loop running, no bus): what is
// refused in which state and with which sentence, what reaches the loop's channels, and the
// answers of the loop's mailbox passed on. A thread of the test stands in for the loop's mailbox.
#include "bytewrist/daemon/request_handler.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <numbers>
#include <thread>

#include "bytewrist/robstride/faults.hpp"

namespace bytewrist::daemon {
namespace {

using control::DaemonState;

kinematics::Workspace shipped_workspace() {
  return *kinematics::Workspace::create(0.7, 0.02, 6.283185);
}

// The loop's side of the mailbox: answers each request with `answer` (its sequence filled in).
class MailboxAnswerer {
 public:
  MailboxAnswerer(loop::RequestMailbox& mailbox, loop::RequestResult answer)
      : mailbox_(mailbox), answer_(answer), thread_([this] { run(); }) {}
  ~MailboxAnswerer() {
    done_ = true;
    thread_.join();
  }
  control::Request taken() const { return taken_.load(); }

 private:
  void run() {
    while (!done_) {
      control::Request request{};
      std::uint64_t sequence = 0;
      if (mailbox_.take(request, sequence)) {
        taken_ = request;
        loop::RequestResult result = answer_;
        result.sequence = sequence;
        mailbox_.answer(result);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

  loop::RequestMailbox& mailbox_;
  const loop::RequestResult answer_;
  std::atomic<control::Request> taken_{control::Request::shutdown};
  std::atomic<bool> done_{false};
  std::thread thread_;  // last: it uses the members above
};

class RequestHandlerTest : public ::testing::Test {
 protected:
  RequestHandlerTest() {
    now_.motors[0].id = 11;
    now_.motors[1].id = 12;
    now_.motors[2].id = 13;
  }

  void write_snapshot(DaemonState state) {
    now_.state = state;
    channels_.snapshot.store(now_);
  }
  void latch_over_temperature_on_motor_2() {
    now_.fault_latched = true;
    now_.fault.kind = control::FaultKind::motor_fault_bits;
    now_.fault.motor = 1;
    now_.fault.bits = robstride::status_fault::over_temperature;
  }

  ipc::Reply set(double roll, double pitch, double yaw, std::optional<double> ttl = {}) {
    ipc::Request request;
    request.command = ipc::Command::set;
    request.rpy = {roll, pitch, yaw};
    request.ttl = ttl;
    return handler_.handle(request);
  }
  ipc::Reply trajectory(std::vector<TimedPose> points) {
    ipc::Request request;
    request.command = ipc::Command::trajectory;
    request.points = std::move(points);
    request.t0 = 100.0;
    return handler_.handle(request);
  }
  // `handler`: this fixture's (a short wait for the loop's answer) or one with the shipped wait.
  ipc::Reply request(ipc::Command command, LoopRequestHandler& handler) {
    ipc::Request request;
    request.command = command;
    return handler.handle(request);
  }
  ipc::Reply forwarded(ipc::Command command) {
    LoopRequestHandler patient{channels_, workspace_, realtime_};
    return request(command, patient);
  }

  // Every plan of the exchange submitted and none taken: the loop holds them all.
  void fill_every_plan() {
    for (std::size_t i = 0; i < loop::TrajectoryExchange::kPlans; ++i) {
      control::Trajectory* plan = channels_.trajectories.acquire();
      ASSERT_NE(plan, nullptr);
      channels_.trajectories.submit(plan);
    }
  }

  loop::StatusRecord now_;
  loop::LoopChannels channels_;
  kinematics::Workspace workspace_ = shipped_workspace();
  std::atomic<bool> realtime_{true};
  LoopRequestHandler handler_{channels_, workspace_, realtime_, 20};
};

TEST_F(RequestHandlerTest, RefusesASetWhileAFaultIsLatchedNamingTheFault) {
  latch_over_temperature_on_motor_2();
  write_snapshot(DaemonState::fault);
  const ipc::Reply reply = set(0.1, 0.0, 0.0);
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.error,
            "set refused in state fault: a fault is latched; clear_fault first "
            "(motor_fault_bits: motor 2 (id 12) status faults over_temperature)");
  EXPECT_EQ(reply.state, "fault");
  EXPECT_EQ(channels_.setpoints.written(), 0u);
}

TEST_F(RequestHandlerTest, RefusesASetBeforeStartUpHasFinished) {
  write_snapshot(DaemonState::starting);
  EXPECT_EQ(set(0.1, 0.0, 0.0).error, "set refused in state starting: start-up has not finished");
}

TEST_F(RequestHandlerTest, HandsAnAcceptedSetToTheLoop) {
  write_snapshot(DaemonState::enabled);
  const ipc::Reply reply = set(0.1, -0.2, 0.3);
  ASSERT_TRUE(reply.ok) << reply.error;
  EXPECT_EQ(reply.clamped, false);
  EXPECT_EQ(reply.state, "enabled");
  EXPECT_EQ(channels_.setpoints.written(), 1u);
  const loop::Setpoint written = channels_.setpoints.read_or({});
  EXPECT_EQ(written.rpy, (std::array<double, 3>{0.1, -0.2, 0.3}));
}

TEST_F(RequestHandlerTest, HandsASetWithoutTimeToLiveToTheLoopAsHeldUntilTheNext) {
  write_snapshot(DaemonState::enabled);
  ASSERT_TRUE(set(0.1, 0.0, 0.0).ok);
  EXPECT_EQ(channels_.setpoints.read_or({}).ttl, std::chrono::nanoseconds{0});
}

TEST_F(RequestHandlerTest, HandsASetsTimeToLiveToTheLoopWithItsSetpoint) {
  write_snapshot(DaemonState::enabled);
  ASSERT_TRUE(set(0.0, 0.5, 0.0, 0.05).ok);
  const loop::Setpoint written = channels_.setpoints.read_or({});
  EXPECT_EQ(written.ttl, std::chrono::milliseconds{50});
  EXPECT_EQ(written.rpy, (std::array<double, 3>{0.0, 0.5, 0.0}));
}

TEST_F(RequestHandlerTest, RepliesWithTheSetpointClampedOntoTheWorkspace) {
  write_snapshot(DaemonState::enabled);
  const ipc::Reply reply = set(0.0, 0.9, 0.0);
  ASSERT_TRUE(reply.ok) << reply.error;
  EXPECT_EQ(reply.clamped, true);
  ASSERT_TRUE(reply.rpy);
  EXPECT_DOUBLE_EQ((*reply.rpy)[1], 0.68);  // radius - margin
  EXPECT_EQ((*reply.rpy)[0], 0.0);
  EXPECT_EQ(channels_.setpoints.read_or({}).rpy, *reply.rpy);
}

TEST_F(RequestHandlerTest, TurnsYawTheShortWayRoundFromTheCommandedYaw) {
  now_.rpy_cmd = {0.0, 0.0, 3.0};
  write_snapshot(DaemonState::enabled);
  const ipc::Reply reply = set(0.0, 0.0, -3.0);  // 6 rad back, or 0.28 rad on
  ASSERT_TRUE(reply.ok) << reply.error;
  EXPECT_EQ(reply.clamped, false);
  EXPECT_NEAR((*reply.rpy)[2], 2.0 * std::numbers::pi - 3.0, 1e-12);
}

TEST_F(RequestHandlerTest, RefusesATrajectoryInEveryStateButEnabled) {
  for (DaemonState state : {DaemonState::starting, DaemonState::ready, DaemonState::enabling,
                            DaemonState::fault, DaemonState::stopping}) {
    write_snapshot(state);
    const ipc::Reply reply = trajectory({{0.0, {0.1, 0.0, 0.0}}});
    EXPECT_FALSE(reply.ok) << to_string(state);
    EXPECT_EQ(reply.error, "trajectory refused in state " + std::string(to_string(state)) +
                               ": the wrist follows a trajectory only while enabled");
    EXPECT_EQ(reply.state, to_string(state));
  }
  EXPECT_EQ(channels_.trajectories.take(), nullptr);
}

TEST_F(RequestHandlerTest, NamesTheLatchedFaultWhenRefusingATrajectory) {
  latch_over_temperature_on_motor_2();
  write_snapshot(DaemonState::fault);
  EXPECT_EQ(trajectory({{0.0, {0.1, 0.0, 0.0}}}).error,
            "trajectory refused in state fault: the wrist follows a trajectory only while enabled "
            "(motor_fault_bits: motor 2 (id 12) status faults over_temperature)");
}

TEST_F(RequestHandlerTest, HandsAnAcceptedTrajectoryToTheLoop) {
  write_snapshot(DaemonState::enabled);
  const ipc::Reply reply = trajectory({{0.0, {0.1, 0.0, 0.0}}, {1.0, {0.0, 0.9, 0.0}}});
  ASSERT_TRUE(reply.ok) << reply.error;
  EXPECT_EQ(reply.points, 2u);
  EXPECT_EQ(reply.t0, 100.0);
  EXPECT_EQ(reply.t_end, 101.0);
  EXPECT_EQ(reply.clamped, true);
  const control::Trajectory* taken = channels_.trajectories.take();
  ASSERT_NE(taken, nullptr);
  EXPECT_EQ(taken->t0(), 100.0);
}

TEST_F(RequestHandlerTest, RefusesATrajectoryWhenEveryPlanStaysInUse) {
  ASSERT_NO_FATAL_FAILURE(fill_every_plan());
  write_snapshot(DaemonState::enabled);
  const ipc::Reply reply = trajectory({{0.0, {0.1, 0.0, 0.0}}});
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.error,
            "trajectory refused: the loop holds the most trajectories it can (one followed, the "
            "rest waiting for their start) and freed none in 50 ms; send a later one when one "
            "has started");
}

TEST_F(RequestHandlerTest, WaitsForThePlanTheLoopFreesInsteadOfRefusing) {
  ASSERT_NO_FATAL_FAILURE(fill_every_plan());
  write_snapshot(DaemonState::enabled);
  std::thread loop([this] {  // a loop late by a few cycles, then taking and freeing one
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    channels_.trajectories.release(channels_.trajectories.take());
  });
  // A wait no host stall outlasts: the test is of the waiting, not of how long it takes.
  LoopRequestHandler patient{channels_, workspace_, realtime_, 20, 600'000};
  ipc::Request request;
  request.command = ipc::Command::trajectory;
  request.points = {{0.0, {0.1, 0.0, 0.0}}};
  const ipc::Reply reply = patient.handle(request);
  loop.join();
  EXPECT_TRUE(reply.ok) << reply.error;
}

TEST_F(RequestHandlerTest, AcceptsABurstOfChunksTheLoopHasNotYetTaken) {
  write_snapshot(DaemonState::enabled);
  // The loop holds one followed and every waiting one; a client catching up sends kInFlight more.
  for (std::size_t i = 0; i < control::kMaxWaitingTrajectories + 1; ++i) {
    channels_.trajectories.submit(channels_.trajectories.acquire());
    ASSERT_NE(channels_.trajectories.take(), nullptr);
  }
  for (std::size_t i = 0; i < loop::TrajectoryExchange::kInFlight; ++i) {
    const ipc::Reply reply = trajectory({{0.0, {0.1, 0.0, 0.0}}});
    EXPECT_TRUE(reply.ok) << i << ": " << reply.error;
  }
}

TEST_F(RequestHandlerTest, RefusesATrajectoryItCannotBuildAsABadField) {
  write_snapshot(DaemonState::enabled);
  const ipc::Reply reply = trajectory({});
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.error, "trajectory: points must hold at least one point");
  EXPECT_EQ(reply.code, "bad_field");
  EXPECT_EQ(channels_.trajectories.take(), nullptr);
}

TEST_F(RequestHandlerTest, ForwardsEnableAndRepliesWithTheLoopsState) {
  write_snapshot(DaemonState::ready);
  MailboxAnswerer loop(channels_.requests, {0, control::Verdict::accepted, DaemonState::enabling});
  const ipc::Reply reply = forwarded(ipc::Command::enable);
  ASSERT_TRUE(reply.ok) << reply.error;
  EXPECT_EQ(reply.state, "enabling");
  EXPECT_EQ(loop.taken(), control::Request::enable);
}

TEST_F(RequestHandlerTest, NamesTheLatchedFaultWhenTheLoopRefusesEnable) {
  latch_over_temperature_on_motor_2();
  write_snapshot(DaemonState::fault);
  MailboxAnswerer loop(channels_.requests, {0, control::Verdict::refused, DaemonState::fault});
  const ipc::Reply reply = forwarded(ipc::Command::enable);
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.error,
            "enable refused in state fault: a fault is latched; clear_fault first "
            "(motor_fault_bits: motor 2 (id 12) status faults over_temperature)");
}

TEST_F(RequestHandlerTest, NamesTheCauseStillPresentWhenClearFaultIsRefused) {
  write_snapshot(DaemonState::fault);
  loop::RequestResult still{0, control::Verdict::refused, DaemonState::fault, true};
  still.cause.kind = control::FaultKind::motor_silent;
  still.cause.motor = 2;
  MailboxAnswerer loop(channels_.requests, still);
  const ipc::Reply reply = forwarded(ipc::Command::clear_fault);
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.error,
            "clear_fault refused in state fault: the cause is still present: motor_silent: motor "
            "3 (id 13)");
  EXPECT_EQ(loop.taken(), control::Request::clear_fault);
}

TEST_F(RequestHandlerTest, SaysSoWhenTheLoopDoesNotAnswer) {
  write_snapshot(DaemonState::enabled);
  const ipc::Reply reply = request(ipc::Command::disable, handler_);
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.error, "the control loop did not answer in time");
}

TEST_F(RequestHandlerTest, ServesStatusFromTheSnapshot) {
  write_snapshot(DaemonState::enabling);
  const nlohmann::json status = handler_.snapshot();
  EXPECT_EQ(status["state"], "enabling");
  EXPECT_EQ(status["loop"]["realtime"], true);
}

// The loop's side of the gains: applies each change to the snapshot it publishes, as the loop's
// next cycle does.
class GainsApplier {
 public:
  GainsApplier(loop::LoopChannels& channels, loop::StatusRecord record)
      : channels_(channels), record_(record), thread_([this] { run(); }) {}
  ~GainsApplier() {
    done_ = true;
    thread_.join();
  }

 private:
  void run() {
    while (!done_) {
      loop::GainsTable table;
      if (channels_.gains.read(table) && table.sequence != record_.gains_applied) {
        for (std::size_t i = 0; i < 3; ++i) {
          if (table.motors[i].sequence == 0) continue;
          record_.motors[i].kp = table.motors[i].kp;
          record_.motors[i].kd = table.motors[i].kd;
        }
        record_.gains_applied = table.sequence;
        channels_.snapshot.store(record_);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

  loop::LoopChannels& channels_;
  loop::StatusRecord record_;
  std::atomic<bool> done_{false};
  std::thread thread_;  // last: it uses the members above
};

class GainsHandlerTest : public RequestHandlerTest {
 protected:
  GainsHandlerTest() {
    for (auto& m : now_.motors) {
      m.kp = 20.0;
      m.kd = 0.4;
    }
  }
  ipc::Reply gains(int motor, std::optional<double> kp, std::optional<double> kd) {
    ipc::Request request;
    request.command = ipc::Command::gains;
    request.motor = motor;
    request.kp = kp;
    request.kd = kd;
    return bounded_.handle(request);
  }

  // The shipped RS05 motors' bounds: kp 20, kd 0.4, factor 2.
  const control::GainBounds bounds_ = control::gain_bounds(20.0, 0.4, 2.0, 500.0, 5.0);
  LoopRequestHandler bounded_{channels_,
                              workspace_,
                              realtime_,
                              2000,
                              LoopRequestHandler::kPlanWaitMs,
                              {bounds_, bounds_, bounds_}};
};

TEST_F(GainsHandlerTest, HandsGainsWithinTheBoundsToTheLoopAndRepliesWithThoseApplied) {
  write_snapshot(DaemonState::enabled);
  GainsApplier loop(channels_, now_);
  const ipc::Reply reply = gains(2, 30.0, 0.6);
  ASSERT_TRUE(reply.ok) << reply.error;
  EXPECT_EQ(reply.motor, 2);
  EXPECT_EQ(reply.kp, 30.0);
  EXPECT_EQ(reply.kd, 0.6);
  EXPECT_EQ(reply.state, "enabled");
  const loop::StatusRecord shown = channels_.snapshot.load();
  EXPECT_EQ(shown.motors[1].kp, 30.0);
  EXPECT_EQ(shown.motors[0].kp, 20.0);  // the others keep theirs
}

TEST_F(GainsHandlerTest, KeepsTheMotorsKdWhenOnlyKpIsGiven) {
  write_snapshot(DaemonState::ready);
  GainsApplier loop(channels_, now_);
  const ipc::Reply reply = gains(1, 25.0, std::nullopt);
  ASSERT_TRUE(reply.ok) << reply.error;
  EXPECT_EQ(reply.kd, 0.4);
}

TEST_F(GainsHandlerTest, RefusesAGainOutsideItsBoundsAndChangesNothing) {
  write_snapshot(DaemonState::enabled);
  const ipc::Reply reply = gains(3, 45.0, std::nullopt);
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.error,
            "gains refused: motor 3: kp 45 is outside [10, 40] N·m/rad (control.tuning_factor of "
            "the configured gain, within the model's range)");
  loop::GainsTable table;
  ASSERT_TRUE(channels_.gains.read(table));
  EXPECT_EQ(table.sequence, 0u);
}

TEST_F(GainsHandlerTest, RefusesGainsBeforeStartUpHasFinished) {
  write_snapshot(DaemonState::starting);
  EXPECT_EQ(gains(1, 25.0, 0.4).error,
            "gains refused in state starting: start-up has not finished");
}

TEST_F(GainsHandlerTest, SaysSoWhenTheLoopDoesNotApplyThem) {
  write_snapshot(DaemonState::enabled);
  ipc::Request request;
  request.command = ipc::Command::gains;
  request.motor = 1;
  request.kp = 25.0;
  LoopRequestHandler impatient{channels_,
                               workspace_,
                               realtime_,
                               20,
                               LoopRequestHandler::kPlanWaitMs,
                               {bounds_, bounds_, bounds_}};
  EXPECT_EQ(impatient.handle(request).error, "the control loop did not answer in time");
}

}  // namespace
}  // namespace bytewrist::daemon
