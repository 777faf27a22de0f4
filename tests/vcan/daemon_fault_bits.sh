#!/usr/bin/env bash
# Emulator fault 'fault 3 over_temperature' while enabled and moving: latches motor_fault_bits and stops all three motors.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/fault_scenario.bash"
fault_scenario 'fault 3 over_temperature' motor_fault_bits
