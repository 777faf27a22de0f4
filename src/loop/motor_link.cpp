#include "bytewrist/loop/motor_link.hpp"

#include <variant>

#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::loop {

namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// A configure step's write or read-back, or a probe's read of canTimeout.
CanFrame setup_frame(robstride::HostId host, robstride::MotorId id,
                     const robstride::DriveSetup& setup, const Outgoing& out) {
  const bool write = out.kind == Outgoing::Kind::configure && out.step < robstride::kSetupWrites;
  if (!write) {
    const std::size_t k = out.kind == Outgoing::Kind::probe
                              ? robstride::kCanTimeoutSetting
                              : static_cast<std::size_t>(out.step - robstride::kSetupWrites) % 3;
    return robstride::encode_read_param(host, id, setup[k].index);
  }
  const robstride::DriveSetting& setting = setup[static_cast<std::size_t>(out.step)];
  const auto frame = robstride::encode_write_param(host, id, setting.index, setting.value);
  return frame ? *frame : robstride::encode_stop(host, id);
}

}  // namespace

MotorLink::MotorLink(const config::LinkSettings& settings, can::CanBus& bus)
    : settings_(settings), bus_(bus) {
  for (std::size_t i = 0; i < 3; ++i) {
    turns_[i] = robstride::TurnTracker(settings_.motors[i].ranges, settings_.report_age);
    turns_[i].set_travel(settings_.travel[i].first, settings_.travel[i].second);
  }
}

void MotorLink::start(const std::array<double, 3>* positions, MonotonicTime now) {
  for (std::size_t i = 0; i < 3; ++i) {
    motors_[i].seen = true;
    motors_[i].last_feedback = now;
    if (positions) {
      motors_[i].position = (*positions)[i];
      turns_[i].start(motors_[i].position, now);  // turn 0: docs/SAFETY.md, "Position wraps"
    }
  }
}

void MotorLink::discount(std::chrono::nanoseconds gap) {
  for (auto& m : motors_) m.last_feedback += gap;
}

void MotorLink::forget_fault_words() noexcept {
  for (auto& m : motors_) m.fault_word = 0;
}

control::BusHealth MotorLink::health() const noexcept {
  if (bus_.state() == can::BusState::interface_down) return control::BusHealth::interface_lost;
  if (bus_.state() == can::BusState::bus_off) return control::BusHealth::bus_off;
  return control::BusHealth::ok;
}

void MotorLink::read(MonotonicTime now) {
  // Replies arrive stamped with this cycle's time: the cycle is when the loop learns of them, and
  // a stall of the loop itself then never looks like a silent motor.
  // Normally one batch; a burst (error frames count towards a batch) is drained a few batches
  // deep, so that the replies never queue behind it.
  foreign_.reset();
  for (int batch = 0; batch < kMaxReadBatches; ++batch) {
    const auto received = bus_.receive_batch(received_);
    const std::size_t count = received ? *received : 0;
    for (std::size_t i = 0; i < count; ++i) {
      auto message = robstride::decode_reply(received_[i], settings_.host, settings_.motors);
      // A frame another program on this computer sent is never a drive's reply.
      if (!message || received_[i].from_this_host) {
        ++unexpected_frames_;
        note_if_foreign(received_[i]);
        continue;
      }
      apply(*message, now);
    }
    if (!bus_.last_batch_full()) break;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    if (sent_[i]) control::record_reply(motors_[i], answered_[i]);
    answered_[i] = false;
  }
}

void MotorLink::note_if_foreign(const CanFrame& frame) noexcept {
  const auto motor = robstride::commanded_motor(frame);
  if (!motor) return;
  for (std::size_t i = 0; i < 3; ++i) {
    if (settings_.motors[i].id == *motor) {
      ++foreign_frames_;
      foreign_ = control::ForeignCommand{static_cast<int>(i), frame.id};
    }
  }
}

void MotorLink::apply(const robstride::Message& message, MonotonicTime now) {
  const robstride::MotorId id = robstride::motor_of(message);
  std::size_t index = 3;
  for (std::size_t i = 0; i < 3; ++i) {
    if (settings_.motors[i].id == id) index = i;
  }
  if (index == 3) {
    ++unexpected_frames_;
    return;
  }
  control::MotorObservation& m = motors_[index];
  std::visit(Overloaded{
                 [&](const robstride::Feedback& fb) {
                   m.seen = true;
                   m.last_feedback = now;
                   m.mode = fb.mode;
                   m.status_faults = fb.faults;
                   if (const auto position = turns_[index].update(fb.position, now)) {
                     m.position = *position;  // multi-turn; a lost turn keeps the last known
                   } else {
                     m.position_doubt = position.error();
                   }
                   m.velocity = fb.velocity;
                   m.torque = fb.torque;
                   m.temperature = fb.temperature;
                   velocity_scales_[index].observe(to_seconds(now), m.position, fb.velocity);
                   answered_[index] = true;
                 },
                 [&](const robstride::FaultReport& report) { m.fault_word = report.faults; },
                 [&](const robstride::ReadParamReply& reply) {
                   note_read_back(m, settings_.setup[index], reply);
                   answered_[index] = true;
                 },
                 [&](const auto&) { ++unexpected_frames_; },
             },
             message);
}

void MotorLink::note_read_back(control::MotorObservation& m, const robstride::DriveSetup& setup,
                               const robstride::ReadParamReply& reply) noexcept {
  for (std::size_t k = 0; k < setup.size(); ++k) {
    if (setup[k].index != reply.index) continue;
    const auto bit = static_cast<std::uint8_t>(1u << k);
    if (robstride::confirms(setup[k], reply)) {
      m.setup_confirmed |= bit;
      m.setup_contradicted &= static_cast<std::uint8_t>(~bit);
      if (k == robstride::kCanTimeoutSetting) ++m.watchdog_confirmations;
    } else if (reply.ok) {  // an index it does not serve is no other value
      m.setup_contradicted |= bit;
      m.setup_confirmed &= static_cast<std::uint8_t>(~bit);
    }
  }
}

std::size_t MotorLink::send(const Outgoing& out) {
  encode(out);
  const auto sent = bus_.send_batch(frames_);
  const std::size_t count = sent ? *sent : 0;
  for (std::size_t i = 0; i < 3; ++i) {
    sent_[i] = i < count;
    if (!sent_[i]) continue;  // the motor goes on with what it was sent last
    if (out.kind == Outgoing::Kind::configure && out.step < robstride::kSetupWrites) {
      const auto bit = static_cast<std::uint8_t>(1u << out.step);  // written now: not yet read back
      motors_[i].setup_confirmed &= static_cast<std::uint8_t>(~bit);
      motors_[i].setup_contradicted &= static_cast<std::uint8_t>(~bit);
    }
    const robstride::OperationCommand& c = out.commands[i];
    motors_[i].commanded = out.kind == Outgoing::Kind::operation && c.kp > 0.0;
    motors_[i].command = c.position;
  }
  return count;
}

void MotorLink::encode(const Outgoing& out) {
  const robstride::HostId host = settings_.host;
  for (std::size_t i = 0; i < 3; ++i) {
    const robstride::BusMotor& motor = settings_.motors[i];
    switch (out.kind) {
      case Outgoing::Kind::stop:
      case Outgoing::Kind::stop_clearing:
        frames_[i] =
            robstride::encode_stop(host, motor.id, out.kind == Outgoing::Kind::stop_clearing);
        break;
      case Outgoing::Kind::configure:
      case Outgoing::Kind::probe: {
        frames_[i] = setup_frame(host, motor.id, settings_.setup[i], out);
        break;
      }
      case Outgoing::Kind::enable:
        frames_[i] = robstride::encode_enable(host, motor.id);
        break;
      case Outgoing::Kind::operation: {
        const auto encoded =
            robstride::encode_operation_control(motor.id, out.commands[i], motor.ranges);
        frames_[i] = encoded ? encoded->frame : robstride::encode_stop(host, motor.id);
        break;
      }
    }
  }
}

}  // namespace bytewrist::loop
