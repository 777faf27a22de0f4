#!/usr/bin/env bash
# One bad config per validation rule, each through both programs that check it: `bytewristctl
# check-config` and `bytewristd --config` (which stops before it touches the bus). Each must exit
# 78 (EX_CONFIG) and name the key with the rule's own message. The unit tests in tests/config/
# prove each rule in the loader; this proves the programs' contract for every one of them.
set -euo pipefail
ctl="${BUILD:?}/tools/bytewristctl"
daemon="${BUILD:?}/src/bytewristd"
shipped="${SRC:?}/config/bytewrist.yaml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# description # sed expression on the shipped config # what stderr must contain
rules=(
  "unknown top-level key#\$a loops: {}#loops: unknown key"
  "unknown nested key#/^  rate_hz:/a\\  rate: 5#loop.rate: unknown key"
  "unknown motor key#0,/kd: 0.4}/s//kd: 0.4, ki: 1}/#motors[0].ki: unknown key"
  "quoted number#s|^  rate_hz: 500|  rate_hz: \"500\"|#loop.rate_hz: "
  "text for a number#s|^  radius: 0.7|  radius: wide|#workspace.radius: "
  "YAML infinity#s|^  max_velocity: 6.0|  max_velocity: .inf|#limits.max_velocity: "
  "YAML NaN#s|^  max_acceleration: 60.0|  max_acceleration: .nan|#limits.max_acceleration: "
  "non-boolean flag#s|^enable_on_start: false|enable_on_start: maybe|#enable_on_start: "
  "two motors#/{id: 3, /,/kd: 0.4}/d#motors: must list exactly 3 motors, got 2"
  "duplicate motor IDs#s|{id: 3, |{id: 2, |#motors[2].id: duplicates the ID 2 of motors[1]"
  "motor ID above 127#s|{id: 3, |{id: 128, |#motors[2].id: must be a motor CAN ID 0..127, got 128"
  "motor ID equal to the host ID#s|^  host_id: 0xFD|  host_id: 3|#motors[2].id: equals can.host_id (3)"
  "host ID is the reply marker#s|^  host_id: 0xFD|  host_id: 0xFE|#can.host_id: 0xFE is the motors' reply marker"
  "host ID beyond 8 bits#s|^  host_id: 0xFD|  host_id: 300|#can.host_id: must be 0..255 (an 8-bit node ID), got 300"
  "unsupported bit rate#s|^  bitrate: 1000000|  bitrate: 800000|#can.bitrate: must be one of the RobStride rates"
  "overlong interface name#s|^  interface: vcan0|  interface: averyveryverylongcan0|#can.interface: must be a network interface name of 1 to 15 characters"
  "unknown motor model#s|{id: 2, model: RS05|{id: 2, model: RS99|#motors[1].model: unknown motor model \"RS99\""
  "Kp beyond the model#0,/kp: 20.0/s//kp: 900.0/#motors[0].kp: must be in [0, 500] (the RS05 Kp range), got 900"
  "negative Kp#0,/kp: 20.0/s//kp: -1.0/#motors[0].kp: must be positive"
  "torque limit beyond the model#0,/limit_torque: 5.5/s//limit_torque: 9.0/#motors[0].limit_torque: must be in [0, 5.5] N*m (the RS05 torque range; 0: its peak), got 9"
  "Kd left out#0,/, kd: 0.4}/s//}/#motors[0].kd"
  "Kp left out#0,/kp: 20.0, /s///#motors[0].kp: is required"
  "Kd beyond the model#0,/kd: 0.4/s//kd: 9.0/#motors[0].kd: must be in [0, 5] (the RS05 Kd range), got 9"
  "direction not +-1#0,/direction: 1/s//direction: 2/#motors[0].direction: must be 1 or -1, got 2"
  "zero offset beyond the range#0,/zero_offset: 0.0/s//zero_offset: 20.0/#motors[0].zero_offset: must lie within the RS05 position range"
  "non-positive length#s|^  l1: 5.0|  l1: 0.0|#geometry.l1: must be a positive length (mm), got 0"
  "geometry failing eq. 1#s|^  R2: 30.0|  R2: 31.0|#geometry: fails eq. 1"
  "non-positive tolerance#s|^  tolerance: 0.05|  tolerance: 0.0|#geometry.tolerance: must be in (0, 1] mm, got 0"
  "singular actuation matrix#s|- \[-1, 1, 0\]|- [1, 0, 0]|#actuation.matrix: is singular"
  "actuation row of two numbers#s|- \[0, -1, 1\]|- [0, -1]|#actuation.matrix[2]: must be a list of 3 numbers"
  "zero workspace radius#s|^  radius: 0.7 |  radius: 0.0 |#workspace.radius: must be in (0, 0.96] rad, got 0"
  "radius beyond the mechanism#s|^  radius: 0.7 |  radius: 1.2 |#workspace.radius: must be in (0, 0.96] rad, got 1.2"
  "margin as wide as the radius#s|^  margin: 0.02|  margin: 0.7|#workspace.margin: must be in [0, workspace.radius)"
  "negative margin#s|^  margin: 0.02|  margin: -0.1|#workspace.margin: must be in [0, workspace.radius)"
  "zero velocity limit#s|^  max_velocity: 6.0|  max_velocity: 0.0|#limits.max_velocity: must be a positive rate (rad/s), got 0"
  "negative acceleration limit#s|^  max_acceleration: 60.0|  max_acceleration: -1.0|#limits.max_acceleration: must be a positive rate (rad/s^2), got -1"
  "temperature warning at the fault#s|^  temperature_warning: 80 |  temperature_warning: 100 |#limits.temperature_warning: must be below limits.temperature_fault (100 °C), got 100"
  "temperature fault at the drive's own#s|^  temperature_fault: 100 |  temperature_fault: 140 |#limits.temperature_fault: must be below the drive's own over-temperature threshold of motors[0] (RS05, 135 °C), so that the daemon stops the wrist first, got 140"
  "loop rate below 50 Hz#s|^  rate_hz: 500|  rate_hz: 10|#loop.rate_hz: must be in [50, 2000] Hz, got 10"
  "loop rate above 2000 Hz#s|^  rate_hz: 500|  rate_hz: 5000|#loop.rate_hz: must be in [50, 2000] Hz, got 5000"
  "RT priority above 99#s|^  rt_priority: 80|  rt_priority: 120|#loop.rt_priority: must be a SCHED_FIFO priority 0..99"
  "CPU below -1#s|^  cpu: -1|  cpu: -2|#loop.cpu: must be a CPU number 0..1023 or -1 (no pinning), got -2"
  "feedback timeout under two periods#s|^  feedback: 0.02|  feedback: 0.001|#timeouts.feedback: must be at least 2 loop periods"
  "non-positive setpoint staleness#s|^  setpoint_stale: 0.5|  setpoint_stale: 0.0|#timeouts.setpoint_stale: must be positive (s), got 0"
  "zero motor watchdog#s|^  motor_can_timeout: 0.1|  motor_can_timeout: 0.0|#timeouts.motor_can_timeout: must be positive: 0 disables the motors' own watchdog"
  "motor watchdog beyond uint32#s|^  motor_can_timeout: 0.1|  motor_can_timeout: 300000.0|#timeouts.motor_can_timeout: must fit the motors' uint32 count of 50 us"
  "motor watchdog under five periods#s|^  motor_can_timeout: 0.1|  motor_can_timeout: 0.005|#timeouts.motor_can_timeout: must be at least 5 loop periods"
  "non-positive start-up timeout#s|^  startup: 0.5|  startup: 0.0|#timeouts.startup: must be positive (s), got 0"
  "empty socket path#s|^  socket: .*|  socket: \"\"|#ipc.socket: must be a socket path of 1 to 107 characters"
  "socket mode beyond 0777#s|^  mode: 0660|  mode: 01777|#ipc.mode: "
  "zero max clients#s|^  max_clients: 64|  max_clients: 0|#ipc.max_clients: must be in 1..4096, got 0"
  "vcan with other programs' frames foreign#s|^  local_frames: trusted.*|  local_frames: foreign|#can.local_frames: must be trusted on a vcan interface (vcan0), where every frame, the motors' replies too, is sent from this computer"
  "local frames neither foreign nor trusted#s|^  local_frames: trusted.*|  local_frames: maybe|#can.local_frames: must be foreign or trusted, got \"maybe\""
  "empty recorder path#s|^  path: .*|  path: \"\"|#recorder.path: must name a file"
  "recorder path of a directory#s|^  path: .*|  path: /var/lib/bytewrist/|#recorder.path: must name a file"
  "non-positive recorder duration#s|^  seconds: 5.0|  seconds: 0.0|#recorder.seconds: must be in (0, 600] s, got 0"
  "recorder larger than its memory bound#s|^  seconds: 5.0|  seconds: 300.0|#recorder.seconds: keeps at most 30000 loop cycles (60 s at 500 Hz; each is locked memory), got 300"
  "no recorder dumps kept#s|^  keep: 20|  keep: 0|#recorder.keep: must be in 1..1000, got 0"
  "unknown log level#s|^log_level: info|log_level: loud|#log_level: must be one of trace, debug, info, warn, error"
)

n=0
for rule in "${rules[@]}"; do
  what=${rule%%#*}
  edit=${rule#*#}
  edit=${edit%#*}
  expected=${rule##*#}
  bad="$tmp/rule-$n.yaml"
  sed -e "$edit" "$shipped" >"$bad"
  cmp -s "$bad" "$shipped" && fail "$what: the edit '$edit' changed nothing"
  for program in check-config daemon; do
    rc=0
    if [ "$program" = check-config ]; then
      "$ctl" check-config "$bad" >"$tmp/out" 2>"$tmp/err" || rc=$?
    else
      "$daemon" --config "$bad" --socket "$tmp/never.sock" >"$tmp/out" 2>"$tmp/err" || rc=$?
    fi
    [ "$rc" -eq 78 ] || fail "$what: $program exited $rc, not 78: $(cat "$tmp/err")"
    grep -qF -- "$expected" "$tmp/err" || fail "$what: $program did not say '$expected': $(cat "$tmp/err")"
  done
  [ ! -e "$tmp/never.sock" ] || fail "$what: the daemon opened its socket with a bad config"
  n=$((n + 1))
done
echo "config_rules: ok: $n rules, each exit 78 with its key and message from check-config and bytewristd"
