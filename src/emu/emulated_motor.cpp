#include "bytewrist/emu/emulated_motor.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::emu {
namespace rs = robstride;

namespace {

// Physics is computed on demand from elapsed time; the idle wake-up only bounds how late a thermal
// fault is noticed (heat builds over seconds), so it can be long and keep an idle emulator cheap.
constexpr nanoseconds kMaxIdle{20'000'000};
constexpr double kBusVoltage = 24.0;
constexpr double kUnderVoltage = 10.5;
constexpr double kTorqueConstant = 0.5;  // N·m/A, to report iqf (RS05: 5.5 N·m at 11 A)

rs::ParamValue zero_of(rs::ParamType type) {
  switch (type) {
    case rs::ParamType::uint8:
      return std::uint8_t{0};
    case rs::ParamType::uint16:
      return std::uint16_t{0};
    case rs::ParamType::uint32:
      return std::uint32_t{0};
    case rs::ParamType::int16:
      return std::int16_t{0};
    case rs::ParamType::float32:
      return 0.0f;
  }
  return 0.0f;
}

template <class T>
T param_as(const rs::ParamValue& value, T fallback) {
  if (const T* v = std::get_if<T>(&value)) return *v;
  return fallback;
}

}  // namespace

EmulatedMotor::EmulatedMotor(const MotorSetup& setup, MonotonicTime now)
    : id_(setup.id),
      ranges_(setup.ranges),
      host_(setup.host),
      timing_(setup.timing),
      physics_(setup.physics),
      physics_time_(now),
      next_report_(now),
      last_frame_(now),
      random_(setup.seed * 1000003u + setup.id) {
  ranges_.velocity *= setup.velocity_scale;
  // A UID that says what it is: "BWEMU" + model digit + ID.
  uid_ = {'B', 'W', 'E', 'M', 'U', 0, 0, setup.id};
  uid_[5] = static_cast<std::uint8_t>(ranges_.name.size() > 3 ? ranges_.name[3] : 0);
  for (const rs::ParamInfo& info : rs::parameter_table()) params_[info.index] = zero_of(info.type);
  const auto set = [this](std::string_view name, rs::ParamValue value) {
    if (auto info = rs::find_param(name)) params_[info->index] = value;
  };
  set("limit_torque", static_cast<float>(ranges_.torque));
  set("loc_kp", 40.0f);
  set("spd_kp", 6.0f);
  set("spd_ki", 0.02f);
  set("cur_kp", 0.17f);
  set("cur_ki", 0.012f);
  set("cur_filt_gain", 0.1f);
  set("spd_filt_gain", 0.1f);
  set("acc_rad", 20.0f);
  set("vel_max", 10.0f);
  set("acc_set", 10.0f);
  set("dcc_set", 10.0f);
  set("EPScan_time", std::uint16_t{1});
}

void EmulatedMotor::advance_to(MonotonicTime now) {
  const auto step = std::chrono::duration_cast<nanoseconds>(
      std::chrono::duration<double>(physics_.params().step));
  if (now <= physics_time_ || step.count() <= 0) return;
  const long steps = static_cast<long>((now - physics_time_) / step);
  TorqueCommand applied;
  const bool runs =
      mode_ == rs::MotorMode::run &&
      param_as<std::uint8_t>(params_.at(rs::param::run_mode), 0) == 0;  // operation control
  if (runs) {
    applied = {command_.position,
               command_.velocity,
               command_.kp,
               command_.kd,
               command_.torque,
               std::min(ranges_.torque, std::abs(static_cast<double>(param_as<float>(
                                            params_.at(rs::param::limit_torque), 0))))};
  }
  physics_.advance(steps, applied);
  physics_time_ += steps * step;
}

rs::Feedback EmulatedMotor::status(bool active_report) const {
  rs::Feedback feedback;
  feedback.motor = id_;
  feedback.host = host_;
  feedback.active_report = active_report;
  feedback.mode = mode_;
  feedback.faults = faults_;
  feedback.position = state().position;
  feedback.velocity = state().velocity;
  feedback.torque = state().torque;
  feedback.temperature = state().temperature;
  return feedback;
}

bool EmulatedMotor::in_blackout(MonotonicTime now) const {
  return blackout_start_ && now >= *blackout_start_ &&
         now < *blackout_start_ + timing_.blackout_length;
}

void EmulatedMotor::reply(rs::Message message, MonotonicTime due, std::vector<Outgoing>& out) {
  if (silent_ || mit_protocol_) return;
  if (drop_fraction_ > 0 &&
      std::uniform_real_distribution<double>(0, 1)(random_) < drop_fraction_) {
    return;
  }
  due += late_;
  if (jitter_.count() > 0) {
    due += nanoseconds(std::uniform_int_distribution<long long>(0, jitter_.count())(random_));
  }
  if (in_blackout(due)) return;
  auto encoded = rs::encode(message, ranges_);
  if (encoded) out.push_back({due, encoded->frame});
}

void EmulatedMotor::latch_fault(std::uint8_t status_bits, std::uint32_t fault_word,
                                MonotonicTime now, std::vector<Outgoing>& out) {
  const bool first = faults_ == 0;
  faults_ |= status_bits;
  mode_ = rs::MotorMode::reset;  // a drive with a fault disables itself
  if (first) reply(rs::FaultReport{id_, host_, fault_word, 0}, now + timing_.status, out);
}

nanoseconds EmulatedMotor::report_period() const {
  const auto n = param_as<std::uint16_t>(params_.at(rs::param::EPScan_time), 1);
  return nanoseconds(std::int64_t{5'000'000} * n + 5'000'000);  // 1 = 10 ms, +5 ms per step
}

std::optional<rs::ParamBytes> EmulatedMotor::read_param(std::uint16_t index) const {
  const auto it = params_.find(index);
  if (it == params_.end()) return std::nullopt;
  switch (index) {  // measured values
    case rs::param::mechPos:
      return rs::encode_param_value(static_cast<float>(state().position));
    case rs::param::mechVel:
      return rs::encode_param_value(static_cast<float>(state().velocity));
    case rs::param::iqf:
      return rs::encode_param_value(static_cast<float>(state().torque / kTorqueConstant));
    case rs::param::VBUS:
      return rs::encode_param_value(
          static_cast<float>(under_voltage_ ? kUnderVoltage : kBusVoltage));
    default:
      return rs::encode_param_value(it->second);
  }
}

void EmulatedMotor::write_param(std::uint16_t index, const rs::ParamValue& value) {
  const auto info = rs::find_param(index);
  if (!info || !rs::check_param_write(*info, value)) return;
  // The control mode changes only while stopped (manual §4.3 precautions).
  if (index == rs::param::run_mode && mode_ == rs::MotorMode::run) return;
  if (index == rs::param::limit_torque) {
    const float limit =
        std::clamp(param_as<float>(value, 0), 0.0f, static_cast<float>(ranges_.torque));
    params_[index] = limit;
    return;
  }
  params_[index] = value;
}

void EmulatedMotor::on_frame(const CanFrame& frame, MonotonicTime now, std::vector<Outgoing>& out) {
  if (!frame.extended) return;  // standard frames: MIT protocol, which this emulator does not speak
  auto message = rs::decode_request(frame, id_, ranges_);
  if (!message) return;  // not addressed to this motor, or not a request
  if (silent_ || mit_protocol_ || in_blackout(now)) return;
  advance_to(now);
  last_frame_ = now;
  if (auto host = rs::host_of(*message)) host_ = *host;
  handle(*message, now, out);
}

void EmulatedMotor::handle(const rs::Message& message, MonotonicTime now,
                           std::vector<Outgoing>& out) {
  const auto status_in = [&](nanoseconds delay) { reply(status(false), now + delay, out); };
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, rs::DeviceIdRequest> ||
                      std::is_same_v<M, rs::SetBaudRate> || std::is_same_v<M, rs::SetProtocol>) {
          reply(rs::DeviceIdReply{id_, uid_}, now + timing_.device_id, out);
        } else if constexpr (std::is_same_v<M, rs::OperationControl>) {
          if (mode_ == rs::MotorMode::run) command_ = m.command;  // in reset: answer, no motion
          status_in(timing_.status);
        } else if constexpr (std::is_same_v<M, rs::Enable>) {
          if (faults_ == 0) {
            mode_ = rs::MotorMode::run;
            command_ = {};  // starts limp: no gains, no torque until the first type 1
          }
          status_in(timing_.enable);
        } else if constexpr (std::is_same_v<M, rs::Stop>) {
          mode_ = rs::MotorMode::reset;
          if (m.clear_fault) faults_ = 0;
          status_in(timing_.status);
        } else if constexpr (std::is_same_v<M, rs::FirmwareVersionRequest>) {
          mode_ = rs::MotorMode::reset;  // the version read also stops the drive
          const std::uint8_t digit =
              static_cast<std::uint8_t>(ranges_.name.size() > 3 ? ranges_.name[3] - '0' : 0);
          reply(rs::FirmwareVersion{id_, host_, mode_, faults_, {0, digit, 1, 0}},
                now + timing_.status, out);
        } else if constexpr (std::is_same_v<M, rs::SetZero>) {
          physics_.set_position(0.0);
          command_.position = 0.0;  // new firmware: the target follows, so the motor does not jump
          if (blackout_after_zero_) blackout_start_ = now + timing_.blackout_delay;
          status_in(timing_.status);
        } else if constexpr (std::is_same_v<M, rs::SetCanId>) {
          id_ = m.new_id;
          reply(rs::DeviceIdReply{id_, uid_}, now + timing_.device_id, out);
        } else if constexpr (std::is_same_v<M, rs::ReadParam>) {
          rs::ReadParamReply answer;
          answer.motor = id_;
          answer.host = host_;
          answer.index = m.index;
          const auto bytes = read_param(m.index);
          answer.ok = bytes.has_value();
          if (bytes) answer.raw = *bytes;
          reply(answer, now + timing_.read_param, out);
        } else if constexpr (std::is_same_v<M, rs::WriteParam>) {
          if (m.value) write_param(m.index, *m.value);  // an unknown index changes nothing
          status_in(timing_.status);
        } else if constexpr (std::is_same_v<M, rs::Save>) {
          status_in(timing_.status);
        } else if constexpr (std::is_same_v<M, rs::SetActiveReport>) {
          active_report_ = m.on;
          next_report_ = now + report_period();
          status_in(timing_.status);
        }
        // Replies (types 2, 17, 21 and the type-0 answer) are not requests: decode_request
        // never yields them for a motor.
      },
      message);
}

void EmulatedMotor::tick(MonotonicTime now, std::vector<Outgoing>& out) {
  advance_to(now);
  const auto timeout_ticks = param_as<std::uint32_t>(params_.at(rs::param::canTimeout), 0);
  if (timeout_ticks != 0 && mode_ == rs::MotorMode::run &&
      now - last_frame_ > timeout_ticks * rs::kCanTimeoutTick) {
    mode_ = rs::MotorMode::reset;  // communication loss: disable (manual §3.3.6)
  }
  if (state().temperature >= physics_.params().over_temperature &&
      !(faults_ & rs::status_fault::over_temperature)) {
    latch_fault(rs::status_fault::over_temperature, rs::fault_word::over_temperature, now, out);
  }
  if (under_voltage_ && !(faults_ & rs::status_fault::under_voltage)) {
    latch_fault(rs::status_fault::under_voltage, rs::fault_word::under_voltage, now, out);
  }
  if (active_report_ && now >= next_report_) {
    if (!in_blackout(now)) reply(status(true), now, out);
    next_report_ += report_period();
    if (next_report_ <= now) next_report_ = now + report_period();  // after a long stall
  }
}

MonotonicTime EmulatedMotor::next_event(MonotonicTime now) const {
  MonotonicTime next = now + kMaxIdle;
  if (active_report_) next = std::min(next, next_report_);
  const auto timeout_ticks = param_as<std::uint32_t>(params_.at(rs::param::canTimeout), 0);
  if (timeout_ticks != 0 && mode_ == rs::MotorMode::run) {
    next = std::min(next, last_frame_ + timeout_ticks * rs::kCanTimeoutTick + nanoseconds(1));
  }
  return next;
}

void EmulatedMotor::inject(const Injection& injection, MonotonicTime now,
                           std::vector<Outgoing>& out) {
  advance_to(now);
  using Kind = Injection::Kind;
  switch (injection.kind) {
    case Kind::silent:
      silent_ = injection.on;
      break;
    case Kind::late:
      late_ = injection.duration;
      break;
    case Kind::jitter:
      jitter_ = injection.duration;
      break;
    case Kind::drop:
      drop_fraction_ = injection.value;
      break;
    case Kind::reset:
      mode_ = rs::MotorMode::reset;  // the next status says so; nothing is latched
      break;
    case Kind::position:
      physics_.set_position(injection.value);
      break;
    case Kind::temperature:
      physics_.set_temperature(injection.value);
      break;
    case Kind::protocol_mit:
      mit_protocol_ = injection.on;
      break;
    case Kind::blackout_after_zero:
      blackout_after_zero_ = injection.on;
      break;
    case Kind::clear:
      silent_ = mit_protocol_ = under_voltage_ = false;
      late_ = jitter_ = nanoseconds{0};
      drop_fraction_ = 0;
      break;
    case Kind::fault:
      switch (injection.fault) {
        case InjectedFault::over_temperature:
          latch_fault(rs::status_fault::over_temperature, rs::fault_word::over_temperature, now,
                      out);
          break;
        case InjectedFault::over_current:
          latch_fault(rs::status_fault::over_current, rs::fault_word::a_phase_over_current, now,
                      out);
          break;
        case InjectedFault::under_voltage:
          under_voltage_ = true;  // a condition: it comes back after a clear until `clear ID`
          latch_fault(rs::status_fault::under_voltage, rs::fault_word::under_voltage, now, out);
          break;
        case InjectedFault::encoder:
          latch_fault(rs::status_fault::magnetic_encoder, rs::fault_word::position_initialization,
                      now, out);
          break;
      }
      break;
  }
}

}  // namespace bytewrist::emu
