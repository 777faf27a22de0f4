"""The whole chain over the maker's USB-CAN module, natively on the host: bytewrist-emu answers as
the module on a pseudo-terminal (--adapter-pty, the serial line's byte rate and the USB delivery
modelled), bytewristd and bytewristctl reach it as robstride-usb:PTY. No vcan, no user-mode Linux.

Start-up, enable, the circle, a drive fault, serial noise on the line, an unplug (interface_lost)
and SIGTERM; the bus verbs on the module; and the start-up refusal of a rate the module cannot
carry. The loop runs at 250 Hz: the highest of the measured rates the module holds (see
docs/PERFORMANCE.md); the shipped 500 Hz is refused over the module."""

import json
import os
import signal
import subprocess
import time

import pytest

import bytewrist_client as bw
import bytewrist_kit as kit

RATE_HZ = 250
# One cycle's motion at limits.max_velocity must stay inside the margin (config validation).
MARGIN = 0.03


def module_config(config, workdir, **overrides):
    """The shipped config on the emulated module at this workdir's pty, at RATE_HZ."""
    device = workdir.file("ttyRS")
    return config(**kit.merged({"can": {"interface": "robstride-usb:" + device},
                                "loop": {"rate_hz": RATE_HZ}, "workspace": {"margin": MARGIN}},
                               overrides)), device


@pytest.fixture
def module_wrist(workdir, config, wrist_on_any_bus):
    """module_wrist(enable=True, inject=()): the emulated module, the daemon on it, ready (and
    enabled); a kit.Wrist with .emulator, .config and .device."""

    def start(enable=True, inject=()):
        c, device = module_config(config, workdir)
        w = wrist_on_any_bus(c, inject=inject, enable=enable, adapter_pty=device)
        w.device = device
        return w
    return start


def test_the_daemon_starts_enables_moves_and_stops_on_sigterm_over_the_module(module_wrist):
    w = module_wrist()
    s = w.status()
    assert s["loop"]["rate_hz"] == RATE_HZ
    assert all(m["mode"] == "run" for m in s["motors"]), s["motors"]
    w.move_to(0.2, -0.1, 0.3)
    w.move_to(-0.15, 0.2, -0.4)
    print("kit: over the module: " + w.timing())
    w.close()
    assert w.daemon.stop(signal.SIGTERM) == 0
    log = w.daemon.log_text()
    assert "all motors stopped; exiting" in log
    assert "starting on robstride-usb:" in log


def test_the_cli_drives_the_circle_over_the_module(module_wrist, workdir):
    w = module_wrist()
    out = workdir.file("circle.csv")
    kit.ctl("circle", "--period", 4, "--cycles", 1, "--record", out, "--socket", w.config.socket,
            check=True)
    rows = open(out).read().splitlines()
    assert len(rows) > 100, rows[:3]
    s = w.assert_enabled()
    assert s["fault"] is None


def test_a_drive_fault_behind_the_module_latches_and_stops_every_motor(module_wrist):
    w = module_wrist()
    w.move_to(0.1, 0.1, 0.0)
    w.expect_faults = ("motor_fault_bits",)
    w.emulator.inject("fault 2 over_current")
    s = w.wait_state("fault")
    assert s["fault"].startswith("motor_fault_bits: motor 2 (id 2)"), s["fault"]
    assert "over_current" in s["fault"], s["fault"]
    w.wait_status(lambda s: w.stopped_motors(s) == 3, "every motor in reset")
    with pytest.raises(bw.RequestRefused):
        w.client.enable()


def unanswered(w, samples=20):
    """Frames the daemon sent less replies it received, at the least over a few samples: the
    replies in flight at a sample vary (and a stall holds more), the ones lost only grow."""
    least = None
    for _ in range(samples):
        bus = w.status()["bus"]
        gap = bus["tx_frames"] - bus["rx_frames"]
        least = gap if least is None else min(least, gap)
        time.sleep(0.01)
    return least


def test_noise_on_the_serial_line_loses_no_reply_and_the_wrist_keeps_tracking(module_wrist):
    w = module_wrist()
    w.move_to(0.2, 0.0, 0.0)
    before = unanswered(w)
    w.set(-0.2, 0.1, 0.2)
    bursts = 40
    for _ in range(bursts):  # each ends in a cut lead just before the next reply's packet
        w.emulator.inject("garbage 300")
        time.sleep(4 * w.config.period)  # replies come between the bursts
    after = unanswered(w)
    print("replies unanswered before the noise %d, after %d bursts %d" % (before, bursts, after))
    assert after - before <= 3, "%d replies lost in %d bursts of noise" % (after - before, bursts)
    w.move_to(-0.2, 0.1, 0.2)
    s = w.assert_enabled()
    assert all(m["mode"] == "run" for m in s["motors"]), s["motors"]


def test_unplugging_the_module_latches_interface_lost(module_wrist):
    w = module_wrist()
    w.move_to(0.1, -0.1, 0.2)
    w.expect_faults = ("interface_lost",)
    w.emulator.inject("unplug")
    s = w.wait_state("fault")
    assert s["fault"].startswith("interface_lost"), s["fault"]
    assert s["bus"]["state"] == "down", s["bus"]
    assert not os.path.exists(w.device)
    w.close()
    # No motor can confirm its stop through a module that is gone.
    assert w.daemon.stop() == 2


def test_the_bus_verbs_reach_the_motors_through_the_module(workdir, config, emulator):
    c, device = module_config(config, workdir)
    emulator(c, adapter_pty=device)
    scan = kit.ctl("scan", "--iface", "robstride-usb:" + device, "--config", c.path, "--json",
                   check=True)
    found = sorted(json.loads(line)["id"] for line in scan.stdout.splitlines() if line.strip())
    assert found == [1, 2, 3], scan.stdout


def test_start_up_waits_for_the_module_to_be_plugged_in(workdir, config, emulator, daemon):
    c, device = module_config(config, workdir, can={"wait_for_interface": 20})
    d = daemon(c)
    kit.wait_until(lambda: "waiting up to" in d.log_text(), "the daemon to wait for the module")
    assert "no device " + device in d.log_text()
    assert d.running()
    emulator(c, adapter_pty=device)
    w = kit.Wrist(d)
    w.wait_state("ready", timeout=40)
    w.close()


def test_the_daemon_refuses_a_rate_the_module_cannot_carry_and_says_the_rate_it_can(
        workdir, config):
    c, device = module_config(config, workdir)
    data = dict(c.data)
    data["loop"] = dict(data["loop"], rate_hz=500)
    data["workspace"] = dict(data["workspace"], margin=0.02)
    path = workdir.file("too-fast.yaml")
    with open(path, "w") as f:
        kit.yaml.safe_dump(data, f, sort_keys=False)
    result = subprocess.run([kit.DAEMON, "--config", path], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, timeout=30)
    assert result.returncode == 78, result.stdout
    assert ("loop.rate_hz: is more than the USB-CAN module carries at 921600 baud: at most "
            "321 Hz") in result.stdout, result.stdout
    assert not os.path.exists(device)  # refused before it looked for the module
