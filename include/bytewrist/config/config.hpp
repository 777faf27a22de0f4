// The validated configuration of one wrist: what config/bytewrist.yaml holds, after load_config()
// has checked every key. Units: millimetres, radians, seconds unless a name says otherwise.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "bytewrist/kinematics/geometry.hpp"

namespace bytewrist::config {

struct MotorConfig {
  int id = 0;                  // CAN ID, 0..127
  std::string model = "RS05";  // RS00..RS06, EL05
  int direction = 1;           // +1 or -1
  double zero_offset = 0.0;    // motor position at the home pose (rad)
  double kp = 0.0;             // operation-control gains (N·m/rad, N·m·s/rad)
  double kd = 0.0;
  double limit_torque = 0.0;  // N·m written to the drive at each enable; 0: the model's peak
  bool zero_stored = false;   // its zero survives a power cycle (saved and checked)
};

struct CanConfig {
  std::string interface = "can0";  // the robot's bus
  int host_id = 0xFD;
  int bitrate = 1000000;   // assumed bus rate, for the bus-load budget
  double bus_share = 1.0;  // the part of the bus left for this wrist (others' traffic: the rest)
  // Start-up waits this long for the interface to exist and be up (a robot's can0 may come up
  // after the service starts); 0: fail at once.
  double wait_for_interface = 20.0;
  // Frames another program on this computer sent (SocketCAN marks them): "foreign" (never
  // feedback; addressed to this wrist's motors, a foreign commander) or "trusted" (as if from the
  // bus: vcan, where every frame is local, the emulator's replies too).
  std::string local_frames = "foreign";
};

struct WorkspaceConfig {
  double radius = 0.7;          // hard limit: pitch^2 + roll^2 < radius^2
  double margin = 0.02;         // setpoints are clamped to radius - margin
  double yaw_limit = 6.283185;  // |yaw| <= yaw_limit: one turn either way from home
};

struct LimitsConfig {
  double max_velocity = 6.0;       // orientation-space rate limit (rad/s)
  double max_acceleration = 60.0;  // orientation-space acceleration limit (rad/s^2)
  // A motor further than following_window (rad) from its command for longer than following_time
  // (s) latches following_error.
  double following_window = 0.3;
  double following_time = 0.2;
  // A motor at or above temperature_warning (°C) is flagged in status; one at or above
  // temperature_fault latches motor_overheated, before the drive's own threshold stops it.
  double temperature_warning = 80.0;
  double temperature_fault = 100.0;
};

struct ControlConfig {
  bool velocity_feedforward = true;  // send the shaped pose's rate as the motors' velocity target
  // Gains changed at run time stay within this factor either way of each motor's kp and kd.
  double tuning_factor = 2.0;
};

struct LoopConfig {
  double rate_hz = 500.0;
  int rt_priority = 80;  // SCHED_FIFO priority; 0 = do not ask for real-time scheduling
  int cpu = -1;          // CPU to pin the loop to; -1 = no affinity
  bool lock_memory = true;
};

struct TimeoutsConfig {
  double feedback = 0.02;  // a motor silent this long is a fault (s)
  double setpoint_stale =
      0.5;  // a setpoint older than this is reported stale; the pose is held (s)
  double motor_can_timeout = 0.1;  // the motors' own canTimeout: a dead daemon stops them (s)
  double startup = 0.5;            // how long start-up waits for each motor's answer (s)
  // After a disable has brought the motion to rest, the drives hold with damping this long (s).
  double disable_damping = 0.5;
};

struct IpcConfig {
  std::string socket = "/run/bytewrist/bytewrist.sock";
  unsigned mode = 0660;  // socket file mode
  std::string group;     // socket file group; empty = the daemon's group
  int max_clients = 64;
};

struct RecorderConfig {
  // Each fault's dump goes beside it, named for its time; relative: in the service's state
  // directory ($STATE_DIRECTORY), else the working directory.
  std::string path = "flight-recorder.csv";
  double seconds = 5.0;
  int keep = 20;  // the newest dumps kept
};

struct Config {
  CanConfig can;
  std::array<MotorConfig, 3> motors;  // stages 1, 2, 3 (nested: motor 2 rides on linkage 1, ...)
  kinematics::Geometry geometry;
  double geometry_tolerance = 0.05;  // allowed error of the eq. 1 design relations (mm)
  std::array<std::array<double, 3>, 3> actuation{
      {{1, 0, 0}, {-1, 1, 0}, {0, -1, 1}}};  // dq = M dtheta
  WorkspaceConfig workspace;
  LimitsConfig limits;
  ControlConfig control;
  LoopConfig loop;
  TimeoutsConfig timeouts;
  IpcConfig ipc;
  RecorderConfig recorder;
  std::string log_level = "info";
  bool enable_on_start = false;
};

// The motors' CAN ids, stages 1, 2, 3.
inline std::array<int, 3> motor_ids(const Config& config) {
  return {config.motors[0].id, config.motors[1].id, config.motors[2].id};
}

}  // namespace bytewrist::config
