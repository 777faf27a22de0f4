# bytewrist: configuration of one wrist (one daemon instance).
# Units: millimetres for geometry, radians and seconds everywhere else unless a key says otherwise.
# Every key is checked at start; an unknown key, a wrong type or an unsafe value stops the daemon
# with a message naming the key (exit 78). `bytewristctl check-config FILE` runs the same check.

can:
  interface: vcan0      # SocketCAN interface (can0 on the robot)
  host_id: 0xFD         # our node ID in the RobStride private protocol
  bitrate: 1000000      # bus rate assumed for the bus-load budget (set on the interface, not here)
  bus_share: 1.0        # the part of the bus this wrist may use; less when an arm shares it (each
                        # cycle is 6 frames of up to 160 bits: 500 Hz needs 480 kbit/s)
  wait_for_interface: 20.0  # start-up waits this long (s) for the interface to exist and be up
  local_frames: trusted # frames other programs on this computer send: trusted on vcan (the emulator's)

# One motor per stage, in stage order. Stage 1 is fixed to the base; stage 2 rides on linkage 1 and
# stage 3 on linkage 2, so each encoder measures its linkage relative to the previous one.
# limit_torque: written into each drive at every enable and read back (N·m; at most the model's
# peak, RS05 5.5; 0: the peak). zero_stored: say true only once the drive's zero is saved and seen
# to survive a power cycle; otherwise an enable after a drive restarted is refused until it is
# re-homed (docs/commissioning.md).
motors:
  - {id: 1, model: RS05, direction: 1, zero_offset: 0.0, limit_torque: 5.5, zero_stored: false,
     kp: 20.0, kd: 0.4}
  - {id: 2, model: RS05, direction: 1, zero_offset: 0.0, limit_torque: 5.5, zero_stored: false,
     kp: 20.0, kd: 0.4}
  - {id: 3, model: RS05, direction: 1, zero_offset: 0.0, limit_torque: 5.5, zero_stored: false,
     kp: 20.0, kd: 0.4}

# Table 1 of the paper. Must satisfy eq. 1: Rl + l2 = h / cos(atan(R1/h)) and Rl + l1 = R2.
geometry:
  R1: 27.35
  R2: 30.0
  h: 27.35
  Rl: 25.0
  l1: 5.0
  l2: 13.68
  tolerance: 0.05       # allowed error of the eq. 1 relations (mm)

# motor - zero_offset = direction * (M * (theta - theta_home)), row i for stage i. The default is the
# nested drive train: q1 = t1, q2 = t2 - t1, q3 = t3 - t2 (relative to home).
actuation:
  matrix:
    - [1, 0, 0]
    - [-1, 1, 0]
    - [0, -1, 1]

workspace:
  radius: 0.7           # hard structural limit: pitch^2 + roll^2 < radius^2 (rad)
  margin: 0.02          # setpoints are clamped onto radius - margin (rad)
  yaw_limit: 6.283185   # |yaw| <= yaw_limit (rad): one turn either way; a client that keeps
                        # turning one way stops there (clamped), never winds the motors out of range

# The paper's fastest circle (radius 0.68 rad, 1 s a turn) needs 4.27 rad/s and 26.8 rad/s^2: these
# run it unlimited, with room for a trajectory's joins. Safe for RS05 drives on this wrist: 6 rad/s
# asks at most ~16 rad/s of a motor (RS05: 50 rad/s) and 60 rad/s^2 about 0.15 N·m of a stage's
# inertia (RS05: 5.5 N·m peak); the command moves at most max_velocity / loop.rate_hz a cycle
# (0.012 rad at 500 Hz), which workspace.margin must cover (checked at start). Commissioning starts
# lower (docs/commissioning.md).
limits:
  max_velocity: 6.0     # orientation-space speed limit of the shaped command (rad/s)
  max_acceleration: 60.0  # orientation-space acceleration limit (rad/s^2)
  # A motor further than this from its command for longer than following_time latches
  # following_error: a jammed linkage, a drive in another mode, another program commanding it.
  # 0.3 rad is many times the lag at the rate limit; at kp 20 it asks more than an RS05's peak.
  following_window: 0.3  # rad, motor side
  following_time: 0.2    # s
  # Well below the drives' own over-temperature threshold (RS05: 135 °C), at which a drive stops
  # by itself: a wrist in a cabinet or a glove box is stopped while its drives are still inside
  # their range. A motor at or above temperature_warning is flagged in status and logged; at or
  # above temperature_fault it latches motor_overheated, and the wrist stops as for any motor fault.
  temperature_warning: 80  # °C
  temperature_fault: 100   # °C

control:
  velocity_feedforward: true  # motors get the shaped pose's rate as velocity target (off: 0)
  tuning_factor: 2.0    # gains set at run time (bytewristctl gains, the view) stay within
                        # [kp / 2, kp * 2] and [kd / 2, kd * 2] of each motor's, and its model's range

loop:
  rate_hz: 500          # control rate (Hz); 1000 is possible on a 1 Mbit/s bus
  rt_priority: 80       # SCHED_FIFO priority; 0 = normal scheduling
  cpu: -1               # pin the loop thread to this CPU; -1 = no pinning
  lock_memory: true     # mlockall so the loop never page-faults

timeouts:
  feedback: 0.02        # a motor silent this long latches a fault (s)
  setpoint_stale: 0.5   # setpoints older than this are reported stale; the pose is held (s)
  motor_can_timeout: 0.1  # the motors' own canTimeout: if the daemon dies they drop to reset (s)
  startup: 0.5          # how long start-up waits for each motor's answers (s)
  disable_damping: 0.5  # after a disable has brought the motion to rest, the drives hold with
                        # damping this long, then stop (s)

ipc:
  # The service bytewrist@WRIST serves /run/bytewrist/WRIST.sock instead, which clients find with
  # --wrist WRIST, or by themselves when it is the only wrist's socket there (docs/clients.md).
  socket: /run/bytewrist/bytewrist.sock
  mode: 0660            # socket file mode (octal, as for chmod); nothing for others (0..0770)
  group: ""             # socket file group ("" = the daemon's own)
  max_clients: 64

recorder:
  # Each fault's dump beside this path, named for its time (flight-recorder-20261224T051203.120Z.csv);
  # relative: in the service's state directory, /var/lib/bytewrist/WRIST.
  path: flight-recorder.csv
  seconds: 5.0          # how much history the ring buffer keeps
  keep: 20              # the newest dumps kept

log_level: info         # trace, debug, info, warn, error
enable_on_start: false  # enable the motors as soon as start-up succeeds
