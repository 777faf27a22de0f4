#!/usr/bin/env bash
# Drive fault 'encoder' on motor 1 while the wrist moves: latched as motor_fault_bits naming it,
# reaction within a few cycles, all motors stopped, cleared and re-enabled (lib/scenarios.bash
# fault_bits_case). daemon_fault_bits.sh proves the latch for one kind; these add each kind, its
# name in the latched reason and the reaction time.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"
fault_bits_case encoder 1 'magnetic_encoder|position_initialization'
