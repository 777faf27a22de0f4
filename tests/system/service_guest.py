"""A Debian system with systemd as PID 1, booted in user-mode Linux, with this build's .deb
installed: test_service.py drives the service `bytewrist@left` in it with the real systemctl,
journalctl and bytewristctl, as a robot owner would.

- The root file system is made by debootstrap once and kept in the machine's cache
  ($BYTEWRIST_CACHE, else ~/.cache/bytewrist), named by what it holds (suite, mirror, packages:
  the .deb's dependencies among them); it is made again when missing or when that changes.
- Each run copies it, installs the freshly built .deb into the copy (dpkg in a chroot, so the
  package's own maintainer scripts create the user and directories), adds the test's units and
  boots it: user-mode Linux with the copy as its root (hostfs) and /lib/systemd/systemd as init.
- In the guest a small agent (a unit of its own) runs the host's requests: the host writes a shell
  script into the guest's /test/requests, the agent runs it as root and writes its output and exit
  status next to it. Everything the tests check goes through the guest's own tools.
"""

import hashlib
import os
import shutil
import subprocess
import time

import bytewrist_kit as kit

SUITE = "bookworm"
MIRROR = os.environ.get("BYTEWRIST_DEBIAN_MIRROR", "http://deb.debian.org/debian")
# What the guest needs besides the package's own dependencies: the CAN tools and ip for vcan0,
# kmod for the CAN modules, procps for ps, python3 for the package's client (test_install.py).
GUEST_PACKAGES = ["systemd", "iproute2", "can-utils", "kmod", "procps", "python3"]
BOOT_TIMEOUT = 180.0
UML = shutil.which("linux.uml") or "/usr/bin/linux.uml"


def cache_dir():
    return os.environ.get("BYTEWRIST_CACHE") or os.path.join(os.path.expanduser("~"), ".cache",
                                                             "bytewrist")


def build_deb(out):
    """The .deb of this build, made by CPack into `out`."""
    log = os.path.join(out, "cpack.log")
    with open(log, "w") as f:
        done = subprocess.run(["cpack", "--config", os.path.join(kit.BUILD, "CPackConfig.cmake"),
                               "-G", "DEB", "-B", out], stdout=f, stderr=subprocess.STDOUT)
    debs = [os.path.join(out, n) for n in os.listdir(out) if n.endswith(".deb")]
    assert done.returncode == 0 and debs, "cpack made no .deb: %s" % kit.tail(log)
    return debs[0]


def real_package(name):
    """`name`, or the package that provides it when it is virtual (debootstrap cannot resolve
    those: libspdlog1.10 provides libspdlog1.10-fmt9)."""
    shown = subprocess.run(["apt-cache", "showpkg", name], capture_output=True, text=True).stdout
    versions = shown.split("Versions: \n", 1)[-1].split("\n", 1)[0].strip()
    if versions:
        return name
    providers = shown.split("Reverse Provides: \n", 1)[-1].split()
    assert providers, "no package is or provides %s (apt-cache showpkg)" % name
    return providers[0]


def deb_depends(deb):
    """The packages the .deb depends on (first of each alternative, no versions)."""
    field = subprocess.run(["dpkg-deb", "-f", deb, "Depends"], capture_output=True, text=True,
                           check=True).stdout
    names = {d.split("|")[0].split("(")[0].strip() for d in field.split(",") if d.strip()}
    return sorted({real_package(n) for n in names})


def cached_root(packages):
    """The debootstrapped root holding `packages`, from the cache or made now (about a minute)."""
    wanted = sorted(set(GUEST_PACKAGES) | set(packages))
    key = hashlib.sha256(("%s %s %s" % (SUITE, MIRROR, " ".join(wanted))).encode()).hexdigest()
    cache = cache_dir()
    root = os.path.join(cache, "service-root-%s-%s" % (SUITE, key[:12]))
    if os.path.exists(os.path.join(root, ".complete")):
        return root
    os.makedirs(cache, exist_ok=True)
    for stale in os.listdir(cache):  # older roots of other package lists
        if stale.startswith("service-root-"):
            shutil.rmtree(os.path.join(cache, stale), ignore_errors=True)
    making = root + ".making"
    log = os.path.join(cache, "debootstrap.log")
    started = time.monotonic()
    with open(log, "w") as f:
        done = subprocess.run(["debootstrap", "--variant=minbase", "--include=" + ",".join(wanted),
                               SUITE, making, MIRROR], stdout=f, stderr=subprocess.STDOUT)
    assert done.returncode == 0, "debootstrap failed: %s" % kit.tail(log)
    with open(os.path.join(making, ".complete"), "w") as f:
        f.write("%s %s %s\n" % (SUITE, MIRROR, " ".join(wanted)))
    os.rename(making, root)
    print("service guest: debootstrap of %s took %.0f s (%s)" % (SUITE, time.monotonic() - started,
                                                                 root))
    return root


AGENT = r"""#!/bin/bash
# Runs the host's requests in order: /test/requests/N.sh as root, its output in
# /test/replies/N.out, then its exit status in /test/replies/N.rc.
cd /test || exit 1
exec 3< <(exec sleep infinity)  # read -t on it: a wait without a process per poll
n=0
: >/test/agent-ready
while :; do
  if [ -f requests/$n.sh ]; then
    bash requests/$n.sh </dev/null >replies/$n.out 2>&1
    echo $? >replies/$n.rc.tmp && mv replies/$n.rc.tmp replies/$n.rc
    n=$((n + 1))
  else
    read -r -t 0.1 -u 3 || true
  fi
done
"""

UNITS = {
    # The agent: in multi-user.target, like any service of the robot.
    "bytewrist-test-agent.service": """[Unit]
Description=The service test's agent (runs the host's requests)
[Service]
ExecStart=/usr/local/sbin/bytewrist-test-agent
[Install]
WantedBy=multi-user.target
""",
    # The wrist's bus: CAN modules and vcan0 up, as a robot's unit would bring up can0.
    "vcan0.service": """[Unit]
Description=vcan0, the emulated wrist bus
Before=multi-user.target
[Service]
Type=oneshot
RemainAfterExit=yes
ExecStart=/sbin/modprobe -a can can-raw vcan
ExecStart=/bin/sh -c 'ip link show vcan0 >/dev/null 2>&1 || ip link add dev vcan0 type vcan'
ExecStart=/sbin/ip link set dev vcan0 up
# Frames reach sockets through ksoftirqd when the CPU is busy: real-time above every bus process,
# as a real-time robot runs its CAN interrupt thread.
ExecStart=/bin/sh -c 'for p in $$(pgrep ksoftirqd); do chrt -f -p 95 $$p; done'
[Install]
WantedBy=multi-user.target
""",
}


class Result:
    def __init__(self, command, returncode, output):
        self.command, self.returncode, self.output = command, returncode, output

    def __repr__(self):
        return "`%s` exited %d:\n%s" % (self.command, self.returncode, self.output)


class Guest:
    """The booted system. run(command) runs a shell command in it as root."""

    def __init__(self, workdir, deb, dropins=()):
        self.workdir = workdir
        self.root = os.path.join(workdir, "root")
        self.console = os.path.join(workdir, "console.log")
        self._next = 0
        self._prepare(deb, dropins)
        self._boot()

    def _prepare(self, deb, dropins):
        started = time.monotonic()
        subprocess.run(["cp", "-a", "--reflink=auto", cached_root(deb_depends(deb)), self.root],
                       check=True)
        shutil.copy(deb, os.path.join(self.root, "tmp", "bytewrist.deb"))
        installed = subprocess.run(["chroot", self.root, "dpkg", "-i", "/tmp/bytewrist.deb"],
                                   capture_output=True, text=True)
        assert installed.returncode == 0, "dpkg -i in the guest's root: %s%s" % (
            installed.stdout, installed.stderr)
        moddir = sorted(os.listdir("/usr/lib/uml/modules"))[-1]
        shutil.copytree(os.path.join("/usr/lib/uml/modules", moddir),
                        os.path.join(self.root, "lib", "modules", moddir))
        os.makedirs(os.path.join(self.root, "test", "requests"))
        os.makedirs(os.path.join(self.root, "test", "replies"))
        agent = os.path.join(self.root, "usr", "local", "sbin", "bytewrist-test-agent")
        with open(agent, "w") as f:
            f.write(AGENT)
        os.chmod(agent, 0o755)
        units = os.path.join(self.root, "etc", "systemd", "system")
        wants = os.path.join(units, "multi-user.target.wants")
        os.makedirs(wants, exist_ok=True)
        for name, text in UNITS.items():
            with open(os.path.join(units, name), "w") as f:
                f.write(text)
            os.symlink("../" + name, os.path.join(wants, name))
        # A test of the test: drop-ins that break the unit on purpose must make the tests fail.
        if dropins:
            folder = os.path.join(units, "bytewrist@.service.d")
            os.makedirs(folder)
            for i, text in enumerate(dropins):
                with open(os.path.join(folder, "%02d-test.conf" % i), "w") as f:
                    f.write(text)
        journald = os.path.join(self.root, "etc", "systemd", "journald.conf.d")
        os.makedirs(journald, exist_ok=True)
        with open(os.path.join(journald, "volatile.conf"), "w") as f:
            # Kept in the root: after a failed run `journalctl -D ROOT/var/log/journal` reads it.
            f.write("[Journal]\nStorage=persistent\nRateLimitBurst=0\n")
        with open(os.path.join(self.root, "etc", "hostname"), "w") as f:
            f.write("wrist\n")
        print("service guest: root copied and the .deb installed in %.0f s" % (
            time.monotonic() - started))

    def _boot(self):
        started = time.monotonic()
        env = dict(os.environ, TMPDIR="/var/tmp")  # the guest's RAM file: not on a small /dev/shm
        with open(self.console, "wb") as console:
            self.uml = subprocess.Popen(
                [UML, "mem=768M", "rootfstype=hostfs", "rootflags=" + self.root, "rw",
                 "init=/lib/systemd/systemd", "con=null", "ssl=null", "con0=null,fd:1",
                 "systemd.show_status=1"],
                stdin=subprocess.DEVNULL, stdout=console, stderr=subprocess.STDOUT, env=env)
        ready = os.path.join(self.root, "test", "agent-ready")

        def booted():
            assert self.uml.poll() is None, "user-mode Linux ended while booting: %s" % (
                kit.tail(self.console, 40))
            return os.path.exists(ready)
        kit.wait_until(booted, "the guest to boot into multi-user.target", timeout=BOOT_TIMEOUT,
                       interval=0.2)
        self.boot_seconds = time.monotonic() - started
        print("service guest: booted in %.0f s" % self.boot_seconds)

    def run(self, command, timeout=60.0, check=True):
        """Runs `command` (bash) in the guest as root; its Result. check: a non-zero exit fails."""
        n = self._next
        self._next += 1
        requests = os.path.join(self.root, "test", "requests")
        with open(os.path.join(requests, "%d.tmp" % n), "w") as f:
            f.write(command + "\n")
        os.rename(os.path.join(requests, "%d.tmp" % n), os.path.join(requests, "%d.sh" % n))
        replies = os.path.join(self.root, "test", "replies")
        rc = os.path.join(replies, "%d.rc" % n)

        def answered():
            assert self.uml.poll() is None, "the guest died: %s" % kit.tail(self.console, 40)
            return os.path.exists(rc)
        kit.wait_until(answered, "the guest to run `%s`" % command, timeout=timeout, interval=0.05)
        with open(rc) as f:
            code = int(f.read().strip() or -1)
        with open(os.path.join(replies, "%d.out" % n), errors="replace") as f:
            result = Result(command, code, f.read())
        if check:
            assert code == 0, result
        return result

    def as_user(self, user, command, **kwargs):
        """`command` run by `user` (a login-less runuser, as the owner's shell would)."""
        return self.run("runuser -u %s -- %s" % (user, command), **kwargs)

    def file(self, path):
        """A file of the guest, read through the host's view of its root."""
        with open(os.path.join(self.root, path.lstrip("/")), errors="replace") as f:
            return f.read()

    def shutdown(self):
        if self.uml.poll() is None:
            try:
                self.run("systemctl poweroff --no-block", timeout=20, check=False)
                self.uml.wait(60)
            except (AssertionError, subprocess.TimeoutExpired):
                self.uml.kill()
                self.uml.wait()
