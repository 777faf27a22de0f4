"""`bytewristctl doctor` on a vcan bus against emulated drives: a healthy wrist passes (exit 0),
and each injected problem is named with its fix: a silent drive, a drive in the MIT protocol, two
drives at one ID, a short transmit queue. test_doctor_usb.py: the module's device permissions."""

import json
import os
import subprocess

import pytest

import bytewrist_kit as kit


def doctor(c, *args, iface=None):
    result = kit.ctl("doctor", "--json", "--config", c.path, "--iface", iface or kit.IFACE, *args)
    findings = [json.loads(line) for line in result.stdout.splitlines() if line.strip()]
    for f in findings:
        print("doctor:", f)
    return result, findings


def failures(findings):
    return [f for f in findings if f["severity"] == "fail"]


def about(findings, subject):
    return [f for f in findings if f["subject"] == subject]


def test_a_healthy_wrist_passes_with_every_motor_found_and_at_home(config, emulator):
    c = config()
    emulator(c)
    result, findings = doctor(c)
    assert result.returncode == 0, result
    assert failures(findings) == []
    for motor in (1, 2, 3):
        said = " | ".join(f["finding"] for f in about(findings, "motor %d" % motor))
        assert "found (uid " in said and "private protocol" in said, said
        assert "firmware 0.5.1.0" in said and "run_mode 0" in said and "canTimeout 0" in said
    zero = about(findings, "zero")
    assert len(zero) == 1 and zero[0]["severity"] == "ok", zero
    assert zero[0]["finding"].endswith(": at home"), zero
    assert all(f["do"] is None for f in findings if f["severity"] == "ok")


def test_a_silent_drive_is_named_not_found_with_what_to_check(config, emulator):
    c = config()
    emulator(c, inject=["silent 2"])
    result, findings = doctor(c)
    assert result.returncode == 1, result
    [missing] = failures(findings)
    assert missing["subject"] == "motor 2", missing
    assert missing["finding"].startswith("not found: no answer in the private or the MIT"), missing
    assert "check its power, wiring and termination" in missing["do"], missing
    assert "bytewristctl scan" in missing["do"], missing


def test_a_drive_in_the_mit_protocol_is_named_with_the_frame_that_switches_it_back(
        config, emulator):
    c = config()
    emulator(c, inject=["protocol 3 mit"])
    result, findings = doctor(c)
    assert result.returncode == 1, result
    [mit] = failures(findings)
    assert mit["subject"] == "motor 3", mit
    assert mit["finding"] == "answers in the MIT protocol, not the private one", mit
    assert mit["do"] == ("switch it back to the private protocol: cansend %s 003#FFFFFFFFFFFF00FD, "
                         "then power-cycle it" % kit.IFACE), mit


def test_two_drives_at_one_id_are_named_with_set_id_as_the_fix(config, emulator):
    c = config()
    emulator(c)
    other = config(name="other.yaml", motors=[
        {"id": 2, "model": "RS05", "direction": 1, "zero_offset": 0.0, "kp": 20.0, "kd": 0.4},
        {"id": 10, "model": "RS05", "direction": 1, "zero_offset": 0.0, "kp": 20.0, "kd": 0.4},
        {"id": 11, "model": "RS05", "direction": 1, "zero_offset": 0.0, "kp": 20.0, "kd": 0.4}])
    emulator(other, name="emu-other")
    result, findings = doctor(c)
    assert result.returncode == 1, result
    [twice] = failures(findings)
    assert twice["subject"] == "motor 2", twice
    assert twice["finding"] == "2 drives answer at this ID", twice
    assert "bytewristctl set-id" in twice["do"], twice


@pytest.fixture
def txqueuelen():
    """Sets the interface's transmit queue length for one test, then puts it back."""
    path = "/sys/class/net/%s/tx_queue_len" % kit.IFACE
    before = open(path).read().strip()

    def set_to(length):
        subprocess.run(["ip", "link", "set", kit.IFACE, "txqueuelen", str(length)], check=True)
    yield set_to
    set_to(before)


def test_a_short_transmit_queue_is_named_with_the_command_that_lengthens_it(config, emulator,
                                                                            txqueuelen):
    c = config()
    emulator(c)
    txqueuelen(10)
    result, findings = doctor(c)
    assert result.returncode == 0, ("a warning, not a failure", result)
    [short] = [f for f in findings if f["finding"].startswith("txqueuelen")]
    assert short["severity"] == "warn", short
    assert short["subject"] == "interface " + kit.IFACE, short
    assert short["do"] == "sudo ip link set %s txqueuelen 1000" % kit.IFACE, short
    txqueuelen(1000)
    _, findings = doctor(c)
    [long] = [f for f in findings if f["finding"].startswith("txqueuelen")]
    assert long["severity"] == "ok" and long["finding"] == "txqueuelen 1000", long


def test_doctor_is_refused_while_the_daemon_holds_the_interface(config, emulator, daemon):
    c = config()
    emulator(c)
    d = daemon(c)
    w = kit.Wrist(d)
    w.wait_state("ready", timeout=40)
    result, findings = doctor(c)
    assert result.returncode == 5 and findings == [], result
    assert "bytewristd (pid %d" % d.pid in result.stderr, result.stderr
    w.close()
