#!/usr/bin/env bash
# Emulator fault 'drop 2 0.7' while enabled and moving: latches replies_missing and stops all three motors.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/fault_scenario.bash"
fault_scenario 'drop 2 0.7' replies_missing
