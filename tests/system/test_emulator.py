"""The emulated drives, the bus verbs and the SocketCAN transport on a real vcan bus, driven by
can-utils as an independent peer: no daemon here."""

import json
import re
import signal
import subprocess
import time

import pytest

import bytewrist_kit as kit


class Peer:
    """cansend on the bus, and the capture's replies to it."""

    def __init__(self, bus):
        self.bus = bus

    def lines_since(self, mark):
        return self.bus.text().splitlines()[mark:]

    def request(self, frame, reply, timeout=5):
        """Sends frame; returns the first new capture line matching the regex `reply`."""
        mark = len(self.bus.text().splitlines())
        subprocess.run(["cansend", kit.IFACE, frame], check=True)

        def answered():
            return next((l for l in self.lines_since(mark) if re.search(reply, l)), None)
        return kit.wait_until(answered, "a reply %s to %s" % (reply, frame), timeout)

    def no_reply(self, frame, reply, seconds=1.0):
        mark = len(self.bus.text().splitlines())
        subprocess.run(["cansend", kit.IFACE, frame], check=True)
        time.sleep(seconds)
        unexpected = [l for l in self.lines_since(mark) if re.search(reply, l)]
        assert not unexpected, "%s was answered: %s" % (frame, unexpected)

    def seen(self, pattern, timeout=5):
        return kit.wait_until(lambda: re.search(pattern, self.bus.text()),
                              "%s on the bus" % pattern, timeout)


def stamp(line):
    return float(re.match(r"\((\d+\.\d+)\)", line).group(1))


@pytest.fixture
def peer(bus):
    return Peer(bus)


def test_the_emulator_answers_the_private_protocol_as_a_drive_does(config, emulator, peer):
    emulator(config())
    peer.request("0000FD01#0000000000000000", r"000001FE#[0-9A-F]{16}")  # device ID, with UID
    peer.request("0300FD02#0000000000000000", r" 028002FD#")  # enable: a status in Run
    peer.request("0400FD02#0000000000000000", r" 020002FD#")  # stop: a status in Reset
    peer.request("1100FD01#3412000000000000", r" 110101FD#0000000000000000")  # unknown index
    peer.request("1100FD01#0570000000000000", r" 110001FD#0570000000000000")  # run_mode = 0
    peer.request("1200FD01#0B70000000002040", r" 020001FD#")  # a write answers with a status
    peer.request("1100FD01#0B70000000000000", r" 110001FD#0B70000000002040")  # and reads back
    peer.request("017FFF03#7FFF7FFF00000000", r" 020003FD#")  # type 1 in Reset: Reset status
    peer.no_reply("0300FD09#0000000000000000", r" [0-9A-F]{4}09(FD|FE)#")  # another ID
    peer.no_reply("001#FFFFFFFFFFFFFFFC", r" [0-9A-F]{8}#")  # a standard (MIT) frame
    # canTimeout = 2000 ticks (100 ms): an enabled motor left alone drops to Reset.
    peer.request("1200FD03#28700000D0070000", r" 020003FD#")
    peer.request("0300FD03#0000000000000000", r" 028003FD#")
    time.sleep(0.5)
    peer.request("017FFF03#7FFF7FFF00000000", r" 020003FD#")
    # Active reports: type 24 every 10 ms until switched off.
    mark = len(peer.bus.text().splitlines())
    peer.request("1800FD01#0102030405060100", r" 020001FD#")
    time.sleep(1)
    peer.request("1800FD01#0102030405060000", r" 020001FD#")
    reports = sum(1 for l in peer.lines_since(mark) if " 180001FD#" in l)
    assert reports >= 30, "only %d type-24 reports in over a second" % reports
    time.sleep(0.3)
    mark = len(peer.bus.text().splitlines())
    time.sleep(0.5)
    assert not [l for l in peer.lines_since(mark) if " 180001FD#" in l], "reports after off"


def test_injected_link_faults_show_on_the_bus_as_a_drive_shows_them(config, emulator, peer):
    emu = emulator(config(), inject=["position 1 0.3"])
    # 0.3 rad: position code (0.3 + 4 pi) * 65535 / 8 pi = 33549
    line = peer.request("0400FD01#0000000000000000", r" 020001FD#")
    assert 33547 <= int(line.split("#")[1][:4], 16) <= 33551, line
    emu.inject("silent 2")
    peer.no_reply("0000FD02#0000000000000000", r" 000002FE#")
    peer.request("0000FD01#0000000000000000", r" 000001FE#")  # the others still answer
    emu.inject("clear 2")
    peer.request("0000FD02#0000000000000000", r" 000002FE#")
    emu.inject("drop 3 1")
    peer.no_reply("0300FD03#0000000000000000", r" 02[0-9A-F]{2}03FD#")
    emu.inject("clear 3")
    peer.request("0400FD03#0000000000000000", r" 020003FD#")
    emu.inject("late 2 300ms")
    reply = peer.request("0000FD02#0000000000000000", r" 000002FE#")
    sent = [l for l in peer.bus.text().splitlines() if " 0000FD02#" in l][-1]
    # Two kernel timestamps of the same capture: the emulator's own delay, not a test duration.
    assert stamp(reply) - stamp(sent) >= 0.3, (sent, reply)
    emu.inject("clear 2")
    emu.inject("protocol 3 mit")
    peer.no_reply("0000FD03#0000000000000000", r" 000003FE#")
    emu.inject("protocol 3 private")
    peer.request("0000FD03#0000000000000000", r" 000003FE#")


DRIVE_FAULTS = {
    # kind: (motor, type-21 data, status-ID byte with the fault bit)
    "over_temperature": (1, "0100000000000000", "0204"),
    "under_voltage": (2, "0400000000000000", "0201"),
    "over_current": (3, "0000010000000000", "0202"),
    "encoder": (1, "0002000000000000", "0208"),
}


@pytest.mark.parametrize("kind", DRIVE_FAULTS)
def test_an_injected_drive_fault_shows_in_type_21_and_the_status_bits(kind, config, emulator,
                                                                      peer):
    motor, word, status = DRIVE_FAULTS[kind]
    emu = emulator(config())
    emu.inject("fault %d %s" % (motor, kind))
    peer.seen(r" 1500%02XFD#%s" % (motor, word))
    peer.request("0400FD%02X#0000000000000000" % motor, r" %s%02XFD#" % (status, motor))
    if kind in ("over_temperature", "encoder"):
        peer.request("0300FD%02X#0000000000000000" % motor, r" %s%02XFD#" % (status, motor))
        peer.request("0400FD%02X#0100000000000000" % motor, r" 0200%02XFD#" % motor)  # cleared


def test_after_a_set_zero_the_reports_pause_as_a_drive_reboots(config, emulator, peer):
    emulator(config(), inject=["blackout-after-zero on"])
    peer.request("1800FD01#0102030405060100", r" 020001FD#")
    zero = peer.request("0600FD01#0100000000000000", r" 020001FD#")
    time.sleep(1.5)
    peer.request("1800FD01#0102030405060000", r" 020001FD#")
    z = stamp([l for l in peer.bus.text().splitlines() if " 0600FD01#" in l][-1])
    reports = [stamp(l) for l in peer.bus.text().splitlines() if " 180001FD#" in l]
    gaps = [(a, b) for a, b in zip(reports, reports[1:]) if a > z and b - a >= 0.040 and
            0.40 <= a - z <= 1.00]
    assert gaps, "no >= 40 ms report gap 0.4-1.0 s after the set-zero (%s)" % zero


def test_scan_and_zero_find_and_zero_the_emulated_motors(config, emulator, bus):
    c = config()
    emulator(c, inject=["position 2 0.4"])
    bus_args = ["--config", c.path, "--iface", kit.IFACE]
    found = [json.loads(l) for l in kit.ctl("scan", *bus_args, "--json", check=True)
             .stdout.splitlines()]
    assert [m["id"] for m in found] == [1, 2, 3]
    assert len({m["uid"] for m in found}) == 3, "the motors do not have distinct UIDs"
    assert re.search(r"^motor 2  uid ", kit.ctl("scan", *bus_args, check=True).stdout, re.M)
    mark = bus.mark()
    refused = kit.ctl("zero", *bus_args, "--id", 2)  # stdin is not a terminal, no --yes
    assert refused.returncode != 0 and "--yes" in refused.stderr
    time.sleep(0.5)
    assert not [l for l in bus.lines()[mark:] if "0600FD02#" in l], "a refused zero was sent"
    reply = json.loads(kit.ctl("zero", *bus_args, "--id", 2, "--yes", "--json",
                               check=True).stdout)
    assert reply["id"] == 2 and reply["zeroed"] is True and reply["faults"] == []
    assert reply["mode"] == "reset" and abs(reply["position"]) < 0.001, reply
    absent = kit.ctl("zero", *bus_args, "--id", 9, "--yes", "--timeout", 300)
    assert absent.returncode != 0 and "motor 9 did not answer" in absent.stderr


def test_the_socketcan_transport_reports_bus_state_frames_and_counters(workdir):
    log = workdir.file("probe.log")
    probe = kit.Process([kit.CAN_PROBE, kit.IFACE, "240"], log)
    try:
        def probed(line):
            kit.wait_until(lambda: line in probe.log_text().splitlines(), repr(line), 10)
        probed("ready")
        for frame, line in (("20000004#0020000000000000", "state passive"),  # CAN_ERR_CRTL
                            ("20000040#0000000000000000", "state bus_off"),
                            ("20000100#0000000000000000", "state restarted"),
                            ("0300FD01#0102030405060708", "frame 0300FD01#0102030405060708")):
            subprocess.run(["cansend", kit.IFACE, frame], check=True)
            probed(line)
        try:
            subprocess.run(["ip", "link", "set", "dev", kit.IFACE, "down"], check=True)
            probed("state down")
        finally:
            subprocess.run(["ip", "link", "set", "dev", kit.IFACE, "up"], check=True)
        probed("state active")
        subprocess.run(["cansend", kit.IFACE, "12345679#02"], check=True)
        probed("frame 12345679#02")
        assert probe.stop(signal.SIGTERM) == 0
        assert "counters tx=0 rx=2 tx_dropped=0 error_frames=3 io_errors=1" in \
            probe.log_text().splitlines()
    finally:
        probe.kill()


