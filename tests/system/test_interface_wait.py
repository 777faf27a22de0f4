"""Start-up before the CAN interface exists: the daemon waits for it (can.wait_for_interface),
says what it waits for, and finds the motors once the interface is there and up; it gives up
after the wait naming the interface, and a stop during the wait is a clean exit."""

import signal
import subprocess

import pytest

import bytewrist_kit as kit

LATE = "vcan5"  # made by the test, after the daemon started


def ip(*args):
    subprocess.run(["ip", "link"] + list(args), check=True, capture_output=True)


@pytest.fixture
def late_interface():
    """The name of an interface that does not exist yet; deleted however the test ends."""
    subprocess.run(["ip", "link", "del", "dev", LATE], capture_output=True)
    yield LATE
    subprocess.run(["ip", "link", "del", "dev", LATE], capture_output=True)


def test_a_daemon_started_before_its_interface_waits_and_finds_the_motors_once_it_is_up(
        config, emulator, daemon, late_interface):
    c = config(can={"interface": late_interface, "wait_for_interface": 20.0})
    d = daemon(c)
    kit.wait_until(lambda: "no CAN interface '%s'" % late_interface in d.log_text(),
                   "the daemon to say it waits for the missing interface")
    assert "waiting up to 20 s for the CAN bus" in d.log_text()

    ip("add", "dev", late_interface, "type", "vcan")  # there, but down
    kit.wait_until(lambda: "interface '%s' is down" % late_interface in d.log_text(),
                   "the daemon to say the interface is down")
    assert d.running(), "the daemon gave up on a down interface before its wait ended"

    emulator(c, iface=late_interface)
    ip("set", "dev", late_interface, "up")
    with d.client() as client:
        s = kit.wait_until(lambda: (lambda s: s if s["state"] == "ready" else None)(
            client.status()), "the daemon to reach ready on the late interface")
    assert [m["id"] for m in s["motors"]] == [1, 2, 3], s["motors"]


def test_a_daemon_whose_interface_never_comes_gives_up_after_the_wait_naming_it(config, daemon):
    c = config(can={"interface": "vcan6", "wait_for_interface": 1.5})
    d = daemon(c)
    assert d.wait(20) == 69, d.log_text()
    log = d.log_text()
    assert "cannot open the CAN bus: no CAN interface 'vcan6'" in log, log
    assert "(waited 1.5 s)" in log, log


def test_without_a_wait_a_missing_interface_fails_at_once(config, daemon):
    c = config(can={"interface": "vcan6", "wait_for_interface": 0})
    d = daemon(c)
    assert d.wait(20) == 69, d.log_text()
    assert "waiting" not in d.log_text()


def test_a_stop_while_waiting_for_the_interface_exits_0_at_once(config, daemon):
    c = config(can={"interface": "vcan6", "wait_for_interface": 25.0})
    d = daemon(c)
    kit.wait_until(lambda: "waiting up to 25 s" in d.log_text(), "the daemon to wait")
    assert d.stop(signal.SIGTERM, timeout=5) == 0, d.log_text()
    assert "stopped while waiting for CAN interface 'vcan6'" in d.log_text()
