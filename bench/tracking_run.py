"""The part of bench/tracking that runs on the bus (inside tools/vcan-run): for feed-forward on and
off, the system kit's emulated drives and daemon (tests/system/bytewrist_kit.py: the same start as
the system tests), then the paper's circle at periods 4, 2 and 1 s recorded by bytewristctl.

  tracking_run.py OUT [RATE]   recordings and logs in OUT/ff-on/ and OUT/ff-off/; with RATE, the
                               loop at RATE Hz with slow-guest settings for user-mode Linux
$BYTEWRIST_EMU_ARGS: more options for bytewrist-emu (shell words), e.g. "--load platform".
"""

import os
import shlex
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "tests", "system"))
import bytewrist_kit as kit  # noqa: E402


def run(out, rate):
    emu_args = shlex.split(os.environ.get("BYTEWRIST_EMU_ARGS", ""))
    guest = {}
    if rate:
        guest = {"loop": {"rate_hz": rate, "rt_priority": 0, "lock_memory": False},
                 "timeouts": {"feedback": 1.0, "motor_can_timeout": 1.0}}
    for ff in ("on", "off"):
        directory = os.path.join(out, "ff-" + ff)
        os.makedirs(directory, exist_ok=True)
        work = kit.Workdir(directory)
        overrides = kit.merged(guest, {"control": {"velocity_feedforward": ff == "on"},
                                       "timeouts": {"startup": 2.0}})
        config = kit.Config(work, **overrides)
        emulator, daemon, wrist = kit.start_wrist(work, config, emu_args=emu_args)
        try:
            for period, cycles in ((4, 3), (2, 4), (1, 8)):
                print("bench-tracking: feed-forward %s: circle period %d s, %d cycles" % (
                    ff, period, cycles), file=sys.stderr)
                kit.ctl("circle", "--socket", config.socket, "--radius", 0.68, "--period", period,
                        "--cycles", cycles, "--record",
                        os.path.join(directory, "circle-%gs-trajectory.csv" % period), check=True,
                        timeout=600)
            wrist.client.disable()
            wrist.close()
        finally:
            daemon.kill()
            emulator.kill()


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    run(sys.argv[1], float(sys.argv[2]) if len(sys.argv) == 3 else None)
