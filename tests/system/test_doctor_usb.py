"""`bytewristctl doctor` over the emulated USB-CAN module, natively on the host: a healthy wrist
behind the module passes, and a module device the user may not open is named with its fix (the
check runs as an unprivileged user: root opens any device)."""

import json
import os
import shutil
import subprocess
import tempfile

import pytest

import bytewrist_kit as kit

NOBODY = 65534


@pytest.fixture
def module(workdir, config, emulator):
    device = workdir.file("ttyRS")
    c = config(can={"interface": "robstride-usb:" + device}, loop={"rate_hz": 250},
               workspace={"margin": 0.03})
    emulator(c, adapter_pty=device)
    return c, device


@pytest.fixture
def readable_copy():
    """A copy of a config where an unprivileged user can read it."""
    folder = tempfile.mkdtemp(prefix="bytewrist-doctor.")
    os.chmod(folder, 0o755)

    def copy(c):
        path = os.path.join(folder, "wrist.yaml")
        shutil.copy(c.path, path)
        os.chmod(path, 0o644)
        return path
    yield copy
    shutil.rmtree(folder, ignore_errors=True)


def doctor_as_nobody(config_path, device):
    result = subprocess.run(
        ["setpriv", "--reuid=%d" % NOBODY, "--regid=%d" % NOBODY, "--clear-groups", kit.CTL,
         "doctor", "--json", "--config", config_path, "--iface", "robstride-usb:" + device],
        capture_output=True, text=True, timeout=60)
    findings = [json.loads(line) for line in result.stdout.splitlines() if line.strip()]
    for f in findings:
        print("doctor:", f)
    return result, findings


def test_a_healthy_wrist_behind_the_module_passes(module):
    c, device = module
    result = kit.ctl("doctor", "--config", c.path)
    print(result.stdout)
    assert result.returncode == 0, result
    assert "ok    module %s: present and accessible, 921600 baud" % device in result.stdout
    assert "ok    zero: pose: rpy [" in result.stdout


def test_a_module_device_the_user_may_not_open_is_named_with_the_group_to_join(
        module, readable_copy):
    c, device = module
    real = os.path.realpath(device)
    mode = os.stat(real).st_mode & 0o7777
    group = subprocess.run(["stat", "-c", "%G", real], capture_output=True, text=True).stdout.strip()
    path = readable_copy(c)
    try:
        # The pty's link lies in this test's private folder: the user is given the device itself.
        os.chmod(real, 0o660)
        result, findings = doctor_as_nobody(path, real)
        assert result.returncode == 1, result
        [denied] = [f for f in findings if f["severity"] == "fail"]
        assert denied["subject"] == "module " + real, denied
        assert denied["finding"] == ("not readable and writable for you (mode 0660, group %s)"
                                     % group), denied
        assert denied["do"] == "sudo usermod -aG %s $USER, then log in again" % group, denied
        os.chmod(real, 0o666)
        result, findings = doctor_as_nobody(path, real)
        assert result.returncode == 0, result
    finally:
        os.chmod(real, mode)
