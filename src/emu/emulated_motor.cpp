#include "bytewrist/emu/emulated_motor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/position_field.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::emu {
namespace rs = robstride;

namespace {

// Physics is computed on demand from elapsed time; the idle wake-up only bounds how late a thermal
// fault is noticed (heat builds over seconds), so it can be long and keep an idle emulator cheap.
constexpr nanoseconds kMaxIdle{20'000'000};
constexpr double kBusVoltage = 24.0;
constexpr double kUnderVoltage = 10.5;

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

// The limits a drive holds a written value to (the model's ranges, docs/robstride-protocol.md §6;
// currents through the torque constant); none for the others.
std::optional<std::pair<float, float>> bounds_of(std::uint16_t index,
                                                 const rs::ModelRanges& ranges) {
  const auto torque = static_cast<float>(ranges.torque);
  const auto speed = static_cast<float>(ranges.velocity);
  const auto current = static_cast<float>(ranges.torque / kTorqueConstant);
  switch (index) {
    case rs::param::limit_torque:
      return std::pair{0.0f, torque};
    case rs::param::limit_spd:
    case rs::param::vel_max:
      return std::pair{0.0f, speed};
    case rs::param::spd_ref:
      return std::pair{-speed, speed};
    case rs::param::limit_cur:
      return std::pair{0.0f, current};
    case rs::param::iq_ref:
      return std::pair{-current, current};
    case rs::param::acc_rad:
    case rs::param::acc_set:
      return std::pair{0.0f, std::numeric_limits<float>::max()};
    default:
      return std::nullopt;
  }
}

template <class T>
T param_as(const rs::ParamValue& value, T fallback) {
  if (const T* v = std::get_if<T>(&value)) return *v;
  return fallback;
}

}  // namespace

EmulatedMotor::EmulatedMotor(const MotorSetup& setup, MonotonicTime now)
    : id_(setup.id),
      keeps_zero_(setup.keeps_zero),
      ranges_(setup.ranges),
      host_(setup.host),
      timing_(setup.timing),
      physics_(setup.physics),
      physics_time_(now),
      drive_(setup.physics.inertia),
      next_report_(now),
      last_frame_(now),
      random_(setup.seed * 1000003u + setup.id) {
  ranges_.velocity *= setup.velocity_scale;
  // A UID that says what it is: "BWEMU" + model digit + place on the bus + ID at the factory.
  uid_ = {'B', 'W', 'E', 'M', 'U', 0, static_cast<std::uint8_t>(setup.slot), setup.id};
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
  // Run-mode limits the manuals give no default for: CSP at PP's default speed, the current limit
  // at the model's peak torque.
  set("limit_spd", 10.0f);
  set("limit_cur", static_cast<float>(ranges_.torque / kTorqueConstant));
  set("EPScan_time", std::uint16_t{1});
  flash_ = {id_, 0.0, params_};
  if (setup.flash) {
    flash_ = *setup.flash;
    for (const auto& [index, value] : setup.flash->params) {
      if (params_.count(index) != 0) params_[index] = value;
    }
    flash_.params = params_;
    id_ = flash_.id;
    zero_offset_ = flash_.zero_offset;
  }
  physics_.set_position(setup.shaft_angle - zero_offset_);
}

void EmulatedMotor::power_cycle(MonotonicTime now) {
  advance_to(now);
  const double shaft = shaft_angle();
  zero_offset_ = keeps_zero_ ? flash_.zero_offset : shaft;  // an unsaved zero is lost
  physics_.set_position(shaft - zero_offset_);
  id_ = flash_.id;
  params_ = flash_.params;
  mode_ = rs::MotorMode::reset;
  faults_ = 0;
  command_ = {};
  active_report_ = false;
  blackout_start_.reset();
  last_frame_ = now;
}

nanoseconds EmulatedMotor::step_length() const {
  return std::chrono::duration_cast<nanoseconds>(
      std::chrono::duration<double>(physics_.params().step));
}

long EmulatedMotor::steps_to(MonotonicTime now) const {
  const nanoseconds step = step_length();
  if (now <= physics_time_ || step.count() <= 0) return 0;
  return static_cast<long>((now - physics_time_) / step);
}

double EmulatedMotor::drive_torque() {
  if (mode_ != rs::MotorMode::run) return 0;
  const std::optional<RunMode> run_mode = this->run_mode();
  if (!run_mode) return 0;  // a run_mode value no mode has: no torque
  const ModeParams params = mode_params();
  if (*run_mode == RunMode::operation) {
    return physics_.torque_of({command_.position, command_.velocity, command_.kp, command_.kd,
                               command_.torque, params.torque_limit});
  }
  return drive_.torque(params, state(), physics_.params().step);
}

void EmulatedMotor::take_step(double torque, double velocity) {
  physics_.take_step(torque, velocity);
  physics_time_ += step_length();
}

void EmulatedMotor::take_uncoupled_step(double torque) {
  physics_.integrate(torque);
  physics_time_ += step_length();
}

void EmulatedMotor::advance_to(MonotonicTime now) {
  const nanoseconds step = step_length();
  const long steps = steps_to(now);
  if (steps <= 0) return;
  const std::optional<RunMode> run_mode = this->run_mode();
  TorqueCommand applied;  // no torque: reset, or a run_mode value no mode has
  if (mode_ == rs::MotorMode::run && run_mode == RunMode::operation) {
    applied = {command_.position, command_.velocity, command_.kp,
               command_.kd,       command_.torque,   mode_params().torque_limit};
  } else if (mode_ == rs::MotorMode::run && run_mode) {
    const ModeParams params = mode_params();
    physics_.advance_under(steps, [this, &params](const MotorState& state, double dt) {
      return drive_.torque(params, state, dt);
    });
    physics_time_ += steps * step;
    return;
  }
  physics_.advance(steps, applied);
  physics_time_ += steps * step;
}

float EmulatedMotor::param_float(std::uint16_t index) const {
  return param_as<float>(params_.at(index), 0.0f);
}

std::optional<RunMode> EmulatedMotor::run_mode() const {
  switch (const auto value = param_as<std::uint8_t>(params_.at(rs::param::run_mode), 0)) {
    case 0:
    case 1:
    case 2:
    case 3:
    case 5:
      return static_cast<RunMode>(value);
    default:
      return std::nullopt;  // 4 and the rest: no mode the manuals document, no motion
  }
}

ModeParams EmulatedMotor::mode_params() const {
  ModeParams p;
  p.loc_ref = param_float(rs::param::loc_ref);
  p.spd_ref = param_float(rs::param::spd_ref);
  p.iq_ref = param_float(rs::param::iq_ref);
  p.limit_spd = param_float(rs::param::limit_spd);
  p.limit_cur = param_float(rs::param::limit_cur);
  p.acc_rad = param_float(rs::param::acc_rad);
  p.torque_limit =
      std::min(ranges_.torque, std::abs(static_cast<double>(param_float(rs::param::limit_torque))));
  return p;
}

// An enable outside operation control: the drive holds where it is until the host writes its
// target (loc_ref reads back as the position; spd_ref and iq_ref as 0). The manuals do not say
// what a drive does here; this is the cautious reading.
void EmulatedMotor::start_run_mode() {
  const std::optional<RunMode> mode = run_mode();
  if (!mode || *mode == RunMode::operation) return;
  drive_.start(*mode, state());
  params_[rs::param::loc_ref] = static_cast<float>(state().position);
  params_[rs::param::spd_ref] = 0.0f;
  params_[rs::param::iq_ref] = 0.0f;
}

rs::Feedback EmulatedMotor::status(bool active_report) const {
  rs::Feedback feedback;
  feedback.motor = id_;
  feedback.host = host_;
  feedback.active_report = active_report;
  feedback.mode = mode_;
  feedback.faults = faults_;
  // The field wraps like the drive's counter; the shaft (and the control law) turn on.
  feedback.position = rs::wrap_to_position_field(state().position, ranges_);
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
  // The host-tool indices the maker's SDK reads (docs/robstride-protocol.md §6).
  switch (index) {
    case rs::host_param::mechOffset:
      return rs::encode_param_value(static_cast<float>(zero_offset_));
    case rs::host_param::mechPos:
      return read_param(rs::param::mechPos);
    case rs::host_param::mechVel:
      return read_param(rs::param::mechVel);
    case rs::host_param::torque_fdb:
      return rs::encode_param_value(static_cast<float>(state().torque));
    default:
      break;
  }
  const auto it = params_.find(index);
  if (it == params_.end()) return std::nullopt;
  switch (index) {            // measured values
    case rs::param::mechPos:  // the same wrapped angle as the status frames
      return rs::encode_param_value(
          static_cast<float>(rs::wrap_to_position_field(state().position, ranges_)));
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
  if (const auto range = bounds_of(index, ranges_)) {
    params_[index] = std::clamp(param_as<float>(value, 0), range->first, range->second);
  } else {
    params_[index] = value;
  }
  if (mode_ != rs::MotorMode::run || run_mode() != RunMode::profile_position) return;
  if (index == rs::param::loc_ref) {  // a PP move, at the speed and acceleration of now
    drive_.move_to(param_float(rs::param::loc_ref), param_float(rs::param::vel_max),
                   param_float(rs::param::acc_set));
  } else if (index == rs::param::vel_max && param_float(index) == 0.0f) {
    drive_.stop_move();  // vel_max = 0 during a move: a controlled stop
  }
}

// The one MIT-protocol exchange emulated (docs/robstride-protocol.md §8.2): a stop (and a fault
// read) answered with response 1, so that a host can tell a drive switched to MIT from a silent
// one. Response 1: standard ID = host; motor ID, position (16 bits), velocity and torque (12 bits),
// mode, fault flag and temperature x10 (12 bits).
void EmulatedMotor::on_mit_frame(const CanFrame& frame, MonotonicTime now,
                                 std::vector<Outgoing>& out) {
  const auto& d = frame.data;
  const bool special = frame.len == 8 && frame.id == id_ &&
                       std::all_of(d.begin(), d.begin() + 6, [](auto b) { return b == 0xFF; });
  const bool stop = special && d[7] == 0xFD && d[6] == 0xFF;
  const bool read_faults = special && d[7] == 0xFB && d[6] != 0xFF;
  if (!(stop || read_faults) || silent_) return;
  advance_to(now);
  if (stop) mode_ = rs::MotorMode::reset;
  const auto code = [](double x, double range, int bits) {
    const double clamped = std::clamp(x, -range, range);
    return static_cast<unsigned>((clamped + range) * ((1u << bits) - 1) / (2 * range));
  };
  const unsigned p =
      code(rs::wrap_to_position_field(state().position, ranges_), ranges_.position, 16);
  const unsigned v = code(state().velocity, ranges_.velocity, 12);
  const unsigned t = code(state().torque, ranges_.torque, 12);
  const auto temp = static_cast<unsigned>(std::clamp(state().temperature * 10, 0.0, 4095.0));
  CanFrame reply;
  reply.extended = false;
  reply.id = host_;
  reply.data = {id_,
                static_cast<std::uint8_t>(p >> 8),
                static_cast<std::uint8_t>(p),
                static_cast<std::uint8_t>(v >> 4),
                static_cast<std::uint8_t>((v & 0xF) << 4 | t >> 8),
                static_cast<std::uint8_t>(t),
                static_cast<std::uint8_t>(static_cast<unsigned>(mode_) << 6 |
                                          (faults_ != 0 ? 0x20 : 0) | (temp >> 8)),
                static_cast<std::uint8_t>(temp)};
  out.push_back({now + timing_.status + late_, reply});
}

void EmulatedMotor::on_frame(const CanFrame& frame, MonotonicTime now, std::vector<Outgoing>& out) {
  if (!frame.extended) {  // standard frames: the MIT protocol, for a drive switched to it
    if (mit_protocol_) on_mit_frame(frame, now, out);
    return;
  }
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
            start_run_mode();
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
          if (run_mode() != RunMode::profile_position) {  // PP ignores it (manual)
            zero_offset_ += state().position;
            physics_.set_position(0.0);
            // New firmware: the target follows, so the motor does not jump.
            command_.position = 0.0;
            params_[rs::param::loc_ref] = 0.0f;
          }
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
          flash_ = {id_, zero_offset_, params_};
          ++saves_;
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
    case Kind::jam:
      physics_.set_jammed(injection.on);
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
    case Kind::power_cycle:
      power_cycle(now);
      break;
    case Kind::clear:
      silent_ = mit_protocol_ = under_voltage_ = false;
      physics_.set_jammed(false);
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
