#!/usr/bin/env bash
# Emulator fault 'late 1 300ms' while enabled and moving: latches replies_missing and stops all three motors.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/fault_scenario.bash"
fault_scenario 'late 1 300ms' replies_missing
