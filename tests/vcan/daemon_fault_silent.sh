#!/usr/bin/env bash
# Emulator fault 'silent 2' while enabled and moving: latches motor_silent and stops all three motors.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/fault_scenario.bash"
fault_scenario 'silent 2' motor_silent 2
