"""The bring-up scenarios of test_bringup.py behind the emulated USB-CAN module, natively on the
host: bytewrist-emu answers as the module on a pseudo-terminal, every verb reaches the drives as
robstride-usb:PTY. No vcan, no user-mode Linux."""

import pytest

from test_bringup import *  # noqa: F401,F403 (the scenarios, run again on this module's bus)

# The version reply is read from the bus capture, which only a vcan bus has.
del test_a_version_reply_is_never_taken_as_feedback_by_a_daemon_or_the_decoder  # noqa: F821

RATE_HZ = 250  # the shipped 500 Hz is more than the module carries
MARGIN = 0.03


@pytest.fixture
def on_bus(workdir, config):
    def make(**overrides):
        device = workdir.file("ttyRS")
        c = config(**kit.merged({"can": {"interface": "robstride-usb:" + device},
                                 "loop": {"rate_hz": RATE_HZ},
                                 "workspace": {"margin": MARGIN}}, overrides))
        return c, "robstride-usb:" + device, {"adapter_pty": device}
    return make
