"""Frames that another program on this computer sends (SocketCAN marks them as local loopback) are
no drive's word when `can.local_frames` is foreign, as on the robot: every account can open
CAN_RAW. Here the emulator is that other program, on a virtual interface named like a real one
(vcan names must say trusted): with the setting foreign its replies are not taken, and start-up
says why; with trusted the same bus finds the motors."""

import subprocess

import pytest

import bytewrist_kit as kit

BUS = "wristbus"  # a vcan interface by another name


@pytest.fixture
def bus_named_like_a_real_one():
    subprocess.run(["ip", "link", "del", "dev", BUS], capture_output=True)
    subprocess.run(["ip", "link", "add", "dev", BUS, "type", "vcan"], check=True)
    subprocess.run(["ip", "link", "set", "dev", BUS, "up"], check=True)
    yield BUS
    subprocess.run(["ip", "link", "del", "dev", BUS], capture_output=True)


def test_replies_sent_from_this_computer_are_not_taken_where_local_frames_are_foreign(
        config, emulator, daemon, bus_named_like_a_real_one):
    c = config(can={"interface": bus_named_like_a_real_one, "local_frames": "foreign"})
    emulator(c, iface=bus_named_like_a_real_one)
    d = daemon(c)
    assert d.wait(30) == 1, d.log_text()
    log = d.log_text()
    assert "start-up refused: motor 1 (id 1) did not answer" in log, log
    assert "that programs on this computer sent were not taken as replies" in log, log


def test_the_same_bus_with_local_frames_trusted_finds_the_motors(
        config, emulator, daemon, bus_named_like_a_real_one):
    c = config(can={"interface": bus_named_like_a_real_one, "local_frames": "trusted"})
    emulator(c, iface=bus_named_like_a_real_one)
    d = daemon(c)
    with d.client() as client:
        s = kit.wait_until(lambda: (lambda s: s if s["state"] == "ready" else None)(
            client.status()), "the daemon to reach ready")
    assert [m["id"] for m in s["motors"]] == [1, 2, 3], s["motors"]
