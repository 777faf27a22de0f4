"""Another controller on the bus commanding this wrist's motors (cansend here, as another daemon,
a bus verb with --force or the maker's tool would): while the wrist may move it latches
foreign_commander naming the frame; otherwise the next enable within 2 s is refused naming it. The
daemon's own frames never come back to its socket, so every such frame it sees is someone else's."""

import subprocess
import time

import pytest

import bytewrist_kit as kit

FOREIGN_QUIET = 2.0  # s: an enable this soon after a foreign command is refused


def cansend(frame):
    subprocess.run(["cansend", kit.IFACE, frame], check=True)


def test_another_hosts_operation_frame_to_motor_2_latches_foreign_commander(config, wrist):
    c = config()
    w = wrist(c)
    w.expect_faults = ("foreign_commander",)
    cansend("017FFF02#80007FFF0A3D147A")  # operation control to motor 2 (type 1 carries no host)
    s = w.wait_state("fault")
    assert s["fault"].startswith(
        "foreign_commander: motor 2 (id 2): frame 0x017FFF02 (type 1) came from another "
        "controller on the bus"), s["fault"]
    assert s["bus"]["foreign_frames"] >= 1, s["bus"]


def test_an_enable_right_after_another_hosts_stop_frame_is_refused_naming_it(config, wrist):
    c = config()
    w = wrist(c, enable=False)
    cansend("0400AA03#0000000000000000")  # host 0xAA stops motor 3
    sent = time.monotonic()
    kit.wait_until(lambda: w.status()["bus"]["foreign_frames"] >= 1, "the daemon to see it")
    with pytest.raises(kit.bytewrist_client.RequestRefused) as refused:
        w.client.enable()
    assert "foreign_commander: motor 3 (id 3): frame 0x0400AA03 (type 4)" in str(refused.value)
    assert w.status()["state"] == "ready"
    time.sleep(max(0.0, sent + FOREIGN_QUIET + 0.1 - time.monotonic()))
    w.enable()

