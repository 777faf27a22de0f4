"""Installs as a robot owner makes them, each into a fresh Debian root that holds only the
runtime (debootstrap of the .deb's own dependencies, python3 and the CAN tools: no compiler, no
test kit; service_guest.py makes and caches it):

- this build's .deb: its maintainer scripts make the service user and /run/bytewrist, and its
  bytewrist-emu, bytewristd, bytewristctl and Python client run the emulated wrist on a vcan bus
  inside that root (tools/vcan-run, then chroot);
- `cmake --install` of this build into /usr/local, then `bytewrist-post-install`: the same
  service user, the same /run/bytewrist, the same units (but for their prefix), and the Python
  client where the root's python3 finds it.

The roots' /proc is mounted in a mount namespace of their own (unshare), as on a booted system;
systemd is not PID 1 there, so daemon-reload is left out (the service test covers it)."""

import os
import shutil
import subprocess

import pytest

import bytewrist_kit as kit
import service_guest

DEVELOPER_PACKAGES = ["g++", "cmake", "libgtest-dev", "python3-pytest", "user-mode-linux"]

# The wrist end to end in the root on vcan0: the installed programs and Python client.
SMOKE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "wrist_smoke.sh")


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """(deb, the cached runtime-only root) for the module."""
    work = str(tmp_path_factory.mktemp("install"))
    deb = service_guest.build_deb(work)
    return deb, service_guest.cached_root(service_guest.deb_depends(deb))


def fresh_root(made, tmp_path, name):
    root = str(tmp_path / name)
    subprocess.run(["cp", "-a", "--reflink=auto", made[1], root], check=True)
    return root


def in_root(root, command, check=True, timeout=300):
    """`command` (sh) in the root as root, with /proc mounted in a namespace of its own."""
    done = subprocess.run(["unshare", "--mount", "--fork", "sh", "-c",
                           'mount -t proc proc "$0/proc" && exec chroot "$0" sh -c "$1"',
                           root, command], capture_output=True, text=True, timeout=timeout)
    if check:
        assert done.returncode == 0, "`%s` in %s exited %d:\n%s%s" % (
            command, root, done.returncode, done.stdout, done.stderr)
    return done


def install_deb(made, root):
    subprocess.run(["cp", made[0], os.path.join(root, "tmp", "bytewrist.deb")], check=True)
    in_root(root, "dpkg -i /tmp/bytewrist.deb")


def test_the_root_holds_the_runtime_only(made, tmp_path):
    listed = in_root(made[1], "dpkg-query -W -f '${Package}\\n'").stdout.split()
    assert "python3" in listed and "libyaml-cpp0.7" in listed, listed
    assert not set(DEVELOPER_PACKAGES) & set(listed), set(DEVELOPER_PACKAGES) & set(listed)


def test_the_deb_in_a_fresh_root_runs_the_emulated_wrist_with_its_daemon_cli_and_client(made,
                                                                                         tmp_path):
    root = fresh_root(made, tmp_path, "deb-root")
    install_deb(made, root)
    for program in ("bytewristd", "bytewristctl", "bytewrist-emu"):
        assert in_root(root, program + " --version").stdout.startswith(program + " "), program
    shutil.copy(SMOKE, os.path.join(root, "tmp", "wrist_smoke.sh"))
    run = subprocess.run(
        [os.path.join(kit.SRC, "tools", "vcan-run"), "--", "unshare", "--mount", "--fork", "sh",
         "-c", 'mount -t proc proc "$0/proc" && mount --bind /dev "$0/dev" && '
               'exec chroot "$0" bash /tmp/wrist_smoke.sh', root],
        capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, "the bus run in the root failed:\n%s%s" % (run.stdout, run.stderr)
    assert "the Python client moved the wrist" in run.stdout, run.stdout
    assert "bytewristd stopped: exit 0" in run.stdout, run.stdout
    print(run.stdout)


def system_of(root, prefix):
    """What an install made of the root: the service account, /run/bytewrist, the units (with
    the prefix spelled /usr), where python3 imports the client from, and the programs' answers."""
    shown = in_root(root, "getent passwd bytewrist; getent group bytewrist; "
                          "stat -c '%U:%G %a' /run/bytewrist /var/lib/bytewrist; cd / && python3 -c "
                          "'import bytewrist, bytewrist.aio, bytewrist_client; "
                          "print(bytewrist.__file__)'; bytewristd --version; "
                          "bytewristctl ik 0 0.3 0 --json").stdout.splitlines()
    units = {}
    for unit in ("bytewrist@.service", "bytewrist-restart@.service"):
        with open(os.path.join(root, prefix.lstrip("/"), "lib/systemd/system", unit)) as f:
            units[unit] = f.read().replace(prefix + "/", "/usr/")
    return shown, units


def test_cmake_install_and_post_install_make_the_system_the_deb_makes(made, tmp_path):
    deb_root = fresh_root(made, tmp_path, "deb-root")
    install_deb(made, deb_root)
    source_root = fresh_root(made, tmp_path, "source-root")
    installed = subprocess.run(["cmake", "--install", kit.BUILD, "--prefix", "/usr/local"],
                               env=dict(os.environ, DESTDIR=source_root), capture_output=True,
                               text=True)
    assert installed.returncode == 0, installed.stdout + installed.stderr
    in_root(source_root, "bytewrist-post-install")

    deb_shown, deb_units = system_of(deb_root, "/usr")
    source_shown, source_units = system_of(source_root, "/usr/local")
    assert deb_shown[0].startswith("bytewrist:x:") and deb_shown[0].endswith(":/usr/sbin/nologin")
    assert deb_shown[2:4] == ["bytewrist:bytewrist 750"] * 2, deb_shown
    assert deb_shown[4] == "/usr/lib/python3/dist-packages/bytewrist/__init__.py", deb_shown
    assert source_shown[4].startswith("/usr/local/lib/python3."), source_shown
    assert source_shown[4].endswith("/dist-packages/bytewrist/__init__.py"), source_shown
    # Account, group, /run/bytewrist and /var/lib/bytewrist, version and the ik answer: the same;
    # units: the same but for the prefix.
    assert source_shown[:4] + source_shown[5:] == deb_shown[:4] + deb_shown[5:]
    assert source_units == deb_units
