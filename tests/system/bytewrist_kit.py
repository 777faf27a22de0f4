"""The system kit: real bytewrist processes on a real vcan bus, each piece written once.

Used by the pytest suite (tests/system/conftest.py wraps these as fixtures) and by the benches and
the demo (`import bytewrist_kit`), which all need "emulated drives, a daemon, a capture of the bus".

  Config      the shipped config (its timing unchanged) with this workdir's paths, dumped with PyYAML
  Emulator    bytewrist-emu with a control FIFO for run-time fault injection
  Daemon      bytewristd; its shipped Python client (python/bytewrist_client.py) talks to it
  Bus         a capture of the whole bus (bus_capture, candump's log format), decoded frame by frame by `bytewristctl decode`
  limit_check the C++ workspace check of a capture (tests/system/bus_limit_check.cpp)

Every process is started here and stopped by its own PID; every wait polls a condition with a
bound. The daemon runs at the shipped timing (500 Hz, feedback timeout 20 ms, the motors'
canTimeout 100 ms) inside user-mode Linux, whose shared host stalls the whole guest now and then:
the bounds are generous and nothing here asserts a duration. A `loop_stalled` fault the test did
not ask for is excused only when the Witness (tests/system/stall_witness.cpp, a SCHED_FIFO 99
sleeper in the same guest) was itself not run for that long at the same moment: then the whole
guest stalled, not the daemon. Every excuse is appended to the stall log (STALL_LOG), which the
ctest entry system.zz_stall_budget holds to a budget for the whole suite.
"""

import atexit
import copy
import csv
import glob
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import warnings

SRC = os.environ.get("SRC") or os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))))
BUILD = os.environ.get("BUILD") or os.path.join(SRC, "build")
IFACE = os.environ.get("IFACE", "vcan0")
CTL = os.path.join(BUILD, "tools", "bytewristctl")
EMU = os.path.join(BUILD, "tools", "bytewrist-emu")
DAEMON = os.path.join(BUILD, "src", "bytewristd")
LIMIT_CHECK = os.path.join(BUILD, "tests", "bus_limit_check")
CAN_PROBE = os.path.join(BUILD, "tests", "can_probe")
ARM_TRAFFIC = os.path.join(BUILD, "tests", "arm_traffic")
BUS_CAPTURE = os.path.join(BUILD, "tests", "bus_capture")
STALL_WITNESS = os.path.join(BUILD, "tests", "stall_witness")
# Each excused stall, one line each (test, fault, the loop's gap, the witness's silence in it).
STALL_LOG = os.environ.get("BYTEWRIST_STALL_LOG") or os.path.join(BUILD, "system-stalls.log")

sys.path.insert(0, os.path.join(SRC, "python"))
import bytewrist_client  # noqa: E402  (the shipped client, not a copy)
import independent_fk  # noqa: E402

import yaml  # noqa: E402  (Debian's python3-yaml)

# The drives answer whatever the guest does: above the daemon's loop (the shipped SCHED_FIFO 80)
# and the test's own clients and tools on the guest's one CPU. Not a daemon timing.
EMULATOR_PRIORITY = 90
WAIT = 30.0  # seconds: the bound of any one wait for the daemon or the emulator
# The witness: above everything (the drives too), waking every 5 ms, logging a gap of 20 ms or
# more. SLACK: how much of the loop's gap the witness may have been running in (its period, the
# wake-ups of the drives and the loop's own period after the guest runs again).
WITNESS_PRIORITY = 99
WITNESS_PERIOD_US = 5000
WITNESS_MIN_GAP_US = 20000
WITNESS_SLACK = 0.015  # seconds


def merged(base, overrides):
    """base with overrides applied recursively (dicts merge, everything else replaces)."""
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def wait_until(condition, what, timeout=WAIT, interval=0.05):
    """Polls condition() until it returns something true (returned); AssertionError after timeout."""
    end = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > end:
            raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))
        time.sleep(interval)


def tail(path, lines=30):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError:
        return "(%s not written)\n" % path


def print_log_tails(folder, names, lines, out=sys.stderr):
    """On a failed run: the tail of each non-empty NAME.log in folder."""
    for name in names:
        path = os.path.join(folder, name + ".log")
        if os.path.exists(path) and os.path.getsize(path):
            print("--- %s (tail)\n%s" % (path, tail(path, lines)), end="", file=out)


class Workdir:
    """Where one scenario's files go: logs and configs on disk, the capture on tmpfs (inside
    user-mode Linux, writes to the host file system are slow enough to stall the guest)."""

    def __init__(self, path=None):
        self.path = path or tempfile.mkdtemp(prefix="bytewrist-system.")
        shm = "/dev/shm" if os.path.isdir("/dev/shm") else self.path
        self.fast = tempfile.mkdtemp(prefix="bytewrist-bus.", dir=shm)

    def file(self, name):
        return os.path.join(self.path, name)


class FileMode(int):
    """A file mode, dumped the way the config file spells it: plain octal (0660)."""


yaml.SafeDumper.add_representer(
    FileMode, lambda dumper, mode: dumper.represent_scalar("tag:yaml.org,2002:int", "0%o" % mode))


class Config:
    """A config file: the shipped one, this workdir's socket and recorder, and the caller's
    overrides (nested dicts: the keys a test is about), written with PyYAML and checked by
    bytewristctl."""

    def __init__(self, workdir, name="wrist.yaml", **overrides):
        with open(os.path.join(SRC, "config", "bytewrist.yaml")) as f:
            data = yaml.safe_load(f)
        local = {"ipc": {"socket": workdir.file("wrist.sock")},
                 "recorder": {"path": workdir.file("flight-recorder.csv")},
                 "can": {"interface": IFACE, "local_frames": "trusted"}}
        data = merged(merged(data, local), overrides)
        # YAML 1.1 reads the socket mode 0660 as the number 432: write it back as chmod octal.
        data["ipc"]["mode"] = FileMode(data["ipc"]["mode"])
        self.data = data
        self.path = workdir.file(name)
        with open(self.path, "w") as f:
            yaml.safe_dump(data, f, sort_keys=False)
        check = subprocess.run([CTL, "check-config", self.path], capture_output=True, text=True)
        if check.returncode != 0:
            raise AssertionError("the test config %s is invalid: %s" % (self.path, check.stderr))

    @property
    def socket(self):
        return self.data["ipc"]["socket"]

    @property
    def recorder(self):
        """The newest flight-recorder dump: the daemon writes each fault's beside recorder.path,
        named for its time (flight-recorder-20261224T051203.120Z.csv); recorder.path itself,
        which never exists, until the first."""
        base = self.data["recorder"]["path"]
        stem, ext = os.path.splitext(base)
        dumps = sorted(glob.glob(glob.escape(stem) + "-" + "[0-9]" * 8 + "T*Z" + ext))
        return dumps[-1] if dumps else base

    @property
    def period(self):
        return 1.0 / self.data["loop"]["rate_hz"]


class Process:
    """A started program, its stderr/stdout in a log file; stopped by its own PID."""

    def __init__(self, argv, log, **popen):
        self.argv = argv
        self.log = log
        self._log_file = open(log, "wb")
        self.proc = subprocess.Popen(argv, stdout=self._log_file, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, **popen)
        self.pid = self.proc.pid

    def running(self):
        return self.proc.poll() is None

    def log_text(self):
        with open(self.log, errors="replace") as f:
            return f.read()

    def send_signal(self, sig):
        if self.running():
            os.kill(self.pid, sig)

    def wait(self, timeout=WAIT):
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError("%s did not exit within %.0f s" % (self.argv[0], timeout))

    def stop(self, sig=signal.SIGTERM, timeout=WAIT):
        """Signal and wait; returns the exit status (negative: killed by that signal)."""
        self.send_signal(sig)
        status = self.wait(timeout)
        self._log_file.close()
        return status

    def kill(self):
        """Cleanup: SIGTERM, then SIGKILL if it does not go."""
        if self.running():
            self.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.send_signal(signal.SIGKILL)
                self.proc.wait()
        self._log_file.close()


class Emulator(Process):
    """bytewrist-emu for a config's motors, with `inject(line)` at run time (its FIFO)."""

    def __init__(self, workdir, config, inject=(), args=(), log_level="info", name="emu",
                 iface=IFACE, adapter_pty=None):
        """adapter_pty: answer as the USB-CAN module on a pseudo-terminal linked there instead
        of on the CAN interface `iface`."""
        self.control = workdir.file(name + ".control")
        bus = ["--adapter-pty", adapter_pty] if adapter_pty else ["--iface", iface]
        argv = [EMU, "--config", config.path] + bus + ["--control", self.control,
                "--log-level", log_level, "--rt-priority", str(EMULATOR_PRIORITY)]
        for line in inject:
            argv += ["--inject", line]
        super().__init__(argv + list(args), workdir.file(name + ".log"))
        wait_until(lambda: self._check_alive() and "emulating " in self.log_text(),
                   "bytewrist-emu to come up")
        # On one CPU the scenarios' timing rests on the drives' priority: never run without it.
        policy = os.sched_getscheduler(self.pid)
        if os.cpu_count() == 1 and policy != os.SCHED_FIFO:
            raise AssertionError("bytewrist-emu is not at SCHED_FIFO on a single CPU")

    def _check_alive(self):
        if not self.running():
            raise AssertionError("bytewrist-emu exited: %s" % tail(self.log))
        return True

    def inject(self, line):
        """A fault injection (bytewrist-emu's control syntax); returns once it is applied."""
        marker = "injected: " + line
        before = self.log_text().count(marker)
        with open(self.control, "w") as fifo:
            fifo.write(line + "\n")
        wait_until(lambda: self.log_text().count(marker) > before,
                   "the emulator to apply '%s'" % line)

    def injection_time(self, line):
        """CLOCK_REALTIME of the last time `line` was applied (the log's local-time stamp; the
        capture's stamps are the same kernel clock as epoch seconds)."""
        import datetime
        pattern = re.compile(r"^\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d+)\].*injected: (.*)$")
        stamp = None
        for text in self.log_text().splitlines():
            match = pattern.match(text)
            if match and match.group(2) == line:
                stamp = match.group(1)
        assert stamp is not None, "no 'injected: %s' in the emulator's log" % line
        return datetime.datetime.strptime(stamp, "%Y-%m-%d %H:%M:%S.%f").timestamp()


class Daemon(Process):
    """bytewristd with a config; `client()` is the shipped Python client on its socket."""

    def __init__(self, workdir, config, args=(), name="daemon", env=None):
        """env: variables to add to the daemon's environment (e.g. an sd_notify socket)."""
        self.config = config
        super().__init__([DAEMON, "--config", config.path, "--socket", config.socket] +
                         list(args), workdir.file(name + ".log"),
                         env=dict(os.environ, **env) if env else None)

    def client(self, timeout=20.0):
        def connected():
            if not self.running():
                raise AssertionError("bytewristd exited %s: %s" % (self.proc.returncode,
                                                                    tail(self.log)))
            try:
                return bytewrist_client.connect(self.config.socket, timeout)
            except bytewrist_client.DaemonUnreachable:
                return None
        return wait_until(connected, "the daemon's socket", timeout=40)

    def thread_scheduling(self):
        """Per thread of the daemon: (name, policy, rt_priority, tid) from
        /proc/PID/task/*/stat."""
        out = []
        for tid in os.listdir("/proc/%d/task" % self.pid):
            try:
                with open("/proc/%d/task/%s/stat" % (self.pid, tid)) as f:
                    stat = f.read()
            except OSError:
                continue  # the thread ended
            name = stat[stat.index("(") + 1:stat.rindex(")")]
            fields = stat[stat.rindex(")") + 2:].split()  # from field 3 (state) on
            # fields 41 policy, 40 rt_priority
            out.append((name, int(fields[38]), int(fields[37]), int(tid)))
        return out

    def assert_loop_scheduling(self):
        """Exactly one thread at SCHED_FIFO, at the config's loop.rt_priority (none at 0): a
        loop that lost its priority makes stalls of its own that look like the host's."""
        priority = self.config.data["loop"]["rt_priority"]

        def fifo_threads():
            return [t for t in self.thread_scheduling() if t[1] == os.SCHED_FIFO]
        if priority != 0:
            wait_until(fifo_threads, "the loop thread at SCHED_FIFO")
        fifo = fifo_threads()
        assert [t[2] for t in fifo] == ([priority] if priority else []), (
            "not exactly one thread (the loop) at SCHED_FIFO %d: %s" % (
                priority, self.thread_scheduling()))


def recorder_tail(config, rows=12):
    """The flight recorder's last cycles before a fault, the columns that tell a silent motor from
    a late loop: period, wake-up lateness, each motor's feedback age and reply misses."""
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and not (
            os.path.exists(config.recorder) and os.path.getsize(config.recorder) > 0):
        time.sleep(0.1)
    try:
        with open(config.recorder, newline="") as f:
            table = list(csv.DictReader(f))[-rows:]
    except OSError as e:
        return "(no flight recorder: %s)" % e
    columns = ["period_us", "wake_late_us", "age_ms1", "age_ms2", "age_ms3", "reply_misses1",
               "reply_misses2", "reply_misses3", "mode1", "mode2", "mode3"]
    lines = ["flight recorder, last %d cycles: %s" % (len(table), " ".join(columns))]
    lines += [" ".join(r.get(c, "?") for c in columns) for r in table]
    return "\n".join(lines)


class StallWarning(UserWarning):
    """A fault no test asked for, latched after a stall of the whole guest (stall_behind_fault)."""


class Witness:
    """The stall witness (tests/system/stall_witness.cpp) of this process: one for all its
    scenarios, started on first use, stopped at exit. It logs each time it was not run for
    WITNESS_MIN_GAP_US or more, as (start, end) in CLOCK_MONOTONIC seconds (time.monotonic())."""

    def __init__(self):
        shm = "/dev/shm" if os.path.isdir("/dev/shm") else tempfile.gettempdir()
        fd, self.path = tempfile.mkstemp(prefix="bytewrist-witness.", suffix=".gaps", dir=shm)
        os.close(fd)
        self.process = Process([STALL_WITNESS, self.path, str(WITNESS_PERIOD_US),
                                str(WITNESS_MIN_GAP_US), str(WITNESS_PRIORITY)],
                               self.path + ".log")
        wait_until(lambda: self._check_alive() and "ready" in self.process.log_text(),
                   "the stall witness to come up")
        assert (os.sched_getscheduler(self.process.pid) == os.SCHED_FIFO and
                os.sched_getparam(self.process.pid).sched_priority == WITNESS_PRIORITY), (
            "the stall witness is not at SCHED_FIFO %d" % WITNESS_PRIORITY)
        self.since = time.monotonic()

    def _check_alive(self):
        if not self.process.running():
            raise AssertionError("the stall witness exited: %s" % self.process.log_text())
        return True

    def gaps(self):
        with open(self.path) as f:
            return [tuple(map(float, line.split())) for line in f if len(line.split()) == 2]

    def silence_within(self, start, end):
        """How long, of [start, end], the witness was not run (seconds): the overlap with its
        longest gap there."""
        self._check_alive()
        assert start >= self.since, "the witness started after the stall it is asked about"
        return max([min(end, b) - max(start, a) for a, b in self.gaps()] + [0.0])

    def stop(self):
        self.process.kill()
        for path in (self.path, self.path + ".log"):
            try:
                os.unlink(path)
            except OSError:
                pass


_witness = None


def witness():
    """This process's stall witness (started here the first time)."""
    global _witness
    if _witness is None:
        _witness = Witness()
        atexit.register(_witness.stop)
    return _witness


def loop_gap(config, stall_ms, after):
    """The loop's gap a `loop_stalled` of stall_ms names, as (start, end) in CLOCK_MONOTONIC
    seconds, or None when the flight recorder's dump does not show it within the wait. The dump
    ends in the cycle that latched, the first after the gap: its last two rows are the cycles
    either side of the gap. `after`: the end of a gap already seen (an older dump is not this
    one's)."""
    def found():
        try:
            with open(config.recorder, newline="") as f:
                rows = list(csv.DictReader(f))
        except OSError:
            return None
        if len(rows) < 2 or float(rows[-1]["t_s"]) <= after:
            return None
        if rows[-1]["fault"] != "loop_stalled":
            raise AssertionError("the dump's last row is no loop_stalled latch: %s" % rows[-1])
        return (float(rows[-2]["t_s"]), float(rows[-1]["t_s"]))
    try:
        return wait_until(found, "the flight recorder's dump of the stall")
    except AssertionError:
        return None


def current_test():
    """The running pytest test's id, or the program's name outside pytest."""
    return os.environ.get("PYTEST_CURRENT_TEST", sys.argv[0]).split(" ")[0]


# A test whose name promises this gets no excuse: a stall-caused fault there fails it.
NO_EXCUSE = re.compile(r"without_a_fault|no_fault|keeps_the_wrist_enabled|stays_enabled|continuous")


def stall_behind_fault(config, status, after=0.0):
    """For a fault the test did not ask for: (sentence, loop gap) when it is a `loop_stalled` that
    the witness backs, or None (a real fault). The daemon names a stall of its loop longer than
    the motors' canTimeout while moving `loop_stalled`; it is the host's, not the daemon's, only
    when the witness, above every thread of the daemon, was itself not run for at least the
    canTimeout (less WITNESS_SLACK) within the loop's gap. `after`: the end of the last gap
    excused (a dump of an earlier stall is not this one's)."""
    fault = status.get("fault") or ""
    match = re.match(r"loop_stalled: the control loop was not run for (\d+) ms", fault)
    if not match:
        return None
    limit = config.data["timeouts"]["motor_can_timeout"]
    gap = loop_gap(config, float(match.group(1)), after)
    if gap is None:
        raise AssertionError("the daemon latched '%s' but its flight recorder wrote no dump of "
                             "it\n%s" % (fault, recorder_tail(config)))
    silence = witness().silence_within(*gap)
    if silence < limit - WITNESS_SLACK:
        raise AssertionError(
            "the daemon latched '%s' but the stall witness ran through it (not run for %.0f ms "
            "of the loop's %.0f ms gap at %.3f-%.3f, canTimeout %.0f ms): the daemon stalled "
            "itself\n%s" % (fault, silence * 1e3, (gap[1] - gap[0]) * 1e3, gap[0], gap[1],
                             limit * 1e3, recorder_tail(config)))
    return ("'loop_stalled' of %s ms, the witness not run for %.0f ms of it (canTimeout %.0f ms)"
            % (match.group(1), silence * 1e3, limit * 1e3), gap)


def record_stall(reason, gap):
    with open(STALL_LOG, "a") as f:
        f.write("%s\t%.3f\t%.3f\t%s\n" % (current_test(), gap[0], gap[1], reason))


class Wrist:
    """A held connection to the daemon with the waits every scenario needs.

    A fault seen in any wait that is not one the scenario expects (expect_faults: the reasons'
    beginnings) is checked with stall_behind_fault: a real fault fails the test at once; one a
    host stall explains is reported (printed and a StallWarning), cleared, and the wrist put back
    as it was (enabled and at its last setpoint) so the scenario goes on checking what it is
    about."""

    MAX_STALLS = 3  # more than this in one scenario is no longer "now and then"

    def __init__(self, daemon):
        self.daemon = daemon
        self.client = daemon.client()
        self.expect_faults = ()
        self.want_enabled = False
        self.setpoint = None
        self.stalls = []
        self.last_gap_end = 0.0
        self.enabled_at = 0.0  # CLOCK_MONOTONIC before the last enable
        witness()  # watching before anything can stall
        daemon.assert_loop_scheduling()

    def status(self):
        return self.client.status()

    def set(self, roll, pitch, yaw):
        """The shipped client's set, remembered for a recovery after a stall."""
        self.setpoint = (roll, pitch, yaw)
        return self.client.set(roll, pitch, yaw)

    def checked(self, s):
        """s, after an unexpected fault in it was failed or (stall) recovered from."""
        if s["state"] != "fault" or (s["fault"] or "").startswith(tuple(self.expect_faults)):
            return s
        # A dump older than the last enable or the last excused gap is another fault's.
        excuse = stall_behind_fault(self.daemon.config, s, max(self.last_gap_end,
                                                               self.enabled_at))
        if excuse is None:
            raise AssertionError("a fault latched that the test did not ask for: %s\n%s" % (
                s["fault"], recorder_tail(self.daemon.config)))
        reason, gap = excuse
        if NO_EXCUSE.search(current_test()):
            raise AssertionError("%s: a host stall, but this test promises no fault" % reason)
        if len(self.stalls) >= self.MAX_STALLS:
            raise AssertionError("a %d-th stall-caused fault in one scenario: %s" % (
                len(self.stalls) + 1, reason))
        self.stalls.append(reason)
        self.last_gap_end = gap[1]
        record_stall(reason, gap)
        report = "host stall, not a daemon fault: %s; cleared and %s" % (
            reason, "re-enabled" if self.want_enabled else "left ready")
        print("kit: " + report)
        warnings.warn(report, StallWarning)

        def cleared():
            try:
                return self.client.clear_fault() or True
            except bytewrist_client.RequestRefused:
                return None
        wait_until(cleared, "clear-fault to be accepted after the stall")
        wait_until(lambda: self.client.status()["state"] == "ready", "ready after the stall")
        if self.want_enabled:
            self.enabled_at = time.monotonic()
            self.client.enable()
            wait_until(lambda: self.checked(self.client.status())["state"] == "enabled",
                       "enabled again after the stall")
            if self.setpoint is not None:
                self.client.set(*self.setpoint)
        return self.client.status()

    def wait_status(self, predicate, what, timeout=WAIT):
        last = {}

        def check():
            last["s"] = self.checked(self.client.status())
            return predicate(last["s"])
        try:
            wait_until(check, what, timeout)
        except AssertionError as e:
            s = last.get("s", {})  # none if no status came in time
            raise AssertionError("%s; last status: state %s, fault %s, rpy_meas %s" % (
                e, s.get("state"), s.get("fault"), s.get("rpy_meas")))
        return last["s"]

    def wait_state(self, state, timeout=WAIT):
        return self.wait_status(lambda s: s["state"] == state, "state %s" % state, timeout)

    def enable(self):
        self.want_enabled = True
        self.enabled_at = time.monotonic()
        self.client.enable()
        return self.wait_state("enabled")

    def disable(self):
        self.want_enabled = False
        self.client.disable()
        return self.wait_state("ready")

    def assert_enabled(self, s=None):
        """Enabled (after a stall-caused fault: enabled again); the status."""
        s = self.checked(s or self.status())
        assert s["state"] == "enabled", "state %s, fault %s" % (s["state"], s["fault"])
        return s

    def move_to(self, roll, pitch, yaw, tolerance=0.03, timeout=60):
        """set, then wait until the measured pose is there. Yaw compares modulo a turn: a yaw
        setpoint is an orientation, reached the short way round; the measured yaw counts turns."""
        reply = self.set(roll, pitch, yaw)
        target = [roll, pitch, yaw]
        return reply, self.wait_status(lambda s: pose_error(s["rpy_meas"], target) < tolerance,
                                       "the wrist to reach %s" % target, timeout)

    def stopped_motors(self, s=None):
        s = s or self.status()
        return sum(1 for m in s["motors"] if m["mode"] == "reset")

    def timing(self, s=None):
        """The loop's and the bus's figures of a status, as the scenarios print them."""
        s = s or self.status()
        loop = s["loop"]
        return ("%d cycles at %g Hz, %d overruns (%.2f %%), %d skipped deadlines, wake latency "
                "max %.1f ms, %d reply misses, %d stall-caused faults" % (
                    loop["cycles"], loop["rate_hz"], loop["overruns"],
                    100.0 * loop["overruns"] / max(1, loop["cycles"]), loop["skipped_deadlines"],
                    loop["wake_latency_max_us"] / 1e3, s["bus"]["reply_misses"],
                    len(self.stalls)))

    def close(self):
        try:
            print("kit: the daemon's loop: " + self.timing())
        except (bytewrist_client.BytewristError, OSError, KeyError):
            pass  # already gone: nothing to report
        self.client.close()


def pose_error(measured, target):
    return max(abs(math.remainder(a - b, 2 * math.pi)) if i == 2 else abs(a - b)
               for i, (a, b) in enumerate(zip(measured, target)))


def start_wrist(workdir, config, inject=(), emu_args=(), enable=True):
    """Emulated drives, the daemon ready, and (unless enable=False) enabled: the start every
    scenario, bench and the demo share. Returns (emulator, daemon, wrist)."""
    emulator = Emulator(workdir, config, inject=inject, args=emu_args)
    daemon = Daemon(workdir, config)
    wrist = Wrist(daemon)
    wrist.wait_state("ready", timeout=40)
    if enable:
        wrist.enable()
    return emulator, daemon, wrist


class Frame(dict):
    """One decoded frame of the capture (bytewristctl decode --json) with its capture time t (the kernel's receive stamp)."""


FROM_DAEMON = (1, 3, 4)


def decode(lines, first_line=0):
    """candump log lines decoded by bytewristctl decode: per line its Frame with its capture time
    t and its line number, or None (not a RobStride frame)."""
    if not lines:
        return []
    decoded = subprocess.run([CTL, "decode", "--json"], input="\n".join(lines) + "\n",
                             capture_output=True, text=True)
    objects = [json.loads(l) for l in decoded.stdout.splitlines() if l.strip()]
    assert len(objects) == len(lines), "decode gave %d objects for %d lines" % (
        len(objects), len(lines))
    frames = []
    for index, (line, obj) in enumerate(zip(lines, objects), start=first_line):
        stamp = re.match(r"\((\d+\.\d+)\)", line)
        frame = None
        if stamp and obj.get("type") is not None:
            frame = Frame(obj)
            frame["t"] = float(stamp.group(1))
            frame["line"] = index  # compares with Bus.mark()
        frames.append(frame)
    return frames


class Bus:
    """The whole bus in candump's log format (tests/system/bus_capture.cpp; kept across the
    interface going down and up), confirmed
    recording by a marker frame it must see; `frames()` decodes what it captured so far."""

    MARKER = "123#0000000000000000"

    def __init__(self, workdir):
        self.path = os.path.join(workdir.fast, "bus.log")
        self.workdir = workdir
        # At 500 Hz the bus carries 3 000 frames a second, more than candump (two system calls a
        # frame) follows in the guest: bus_capture takes them in batches, with a receive buffer for
        # seconds of them, and reports any frame it lost, which voids what a test concludes.
        self.process = Process([BUS_CAPTURE, IFACE], self.path)
        self._markers = 0
        self._decoded = []  # per line of lines(): its Frame, or None (not a RobStride frame)

        def recording():
            subprocess.run(["cansend", IFACE, self.MARKER], stderr=subprocess.DEVNULL)
            time.sleep(0.1)
            return self.MARKER in self.text()
        wait_until(recording, "the bus capture to record")

    def text(self):
        with open(self.path, errors="replace") as f:
            return f.read()

    def lines(self):
        """RobStride traffic only: 29-bit IDs (no marker, no other node's standard frames); whole
        lines only (the capture may be writing the last one)."""
        text = self.text()
        return [l for l in text[:text.rfind("\n") + 1].splitlines()
                if re.search(r" [0-9A-F]{8}#", l)]

    def caught_up(self):
        """Waits until the capture has written every frame sent so far: it sends a marker of its
        own and waits to see it (vcan keeps frames in order, and the capture writes in batches, so
        a process that just ended may have frames the file does not hold yet). Returns the bus."""
        self._markers += 1
        marker = "124#%016X" % self._markers
        subprocess.run(["cansend", IFACE, marker], stderr=subprocess.DEVNULL, check=True)
        wait_until(lambda: marker in self.text(), "the bus capture to catch up")
        return self

    def mark(self):
        """A position in the capture: frames(since=mark) is what came after."""
        return len(self.lines())

    def frames(self, since=0):
        """The decoded frames from line `since` on. Each line is decoded once (at 500 Hz the
        capture grows by 1 500 frames a second, and decoding it whole on every poll would load
        the guest's one CPU the daemon runs on)."""
        lost = re.findall(r"DROPCOUNT: .*", self.text())
        assert not lost, "the bus capture lost frames (%s): what it shows is not the bus" % lost[-1]
        lines = self.lines()
        self._decoded += decode(lines[len(self._decoded):], first_line=len(self._decoded))
        return [f for f in self._decoded[since:] if f is not None]

    def save(self, path):
        with open(path, "w") as f:
            f.write("\n".join(self.lines()) + "\n")
        return path

    def stop(self):
        self.process.kill()


def from_daemon(f):
    return f["type"] in FROM_DAEMON and f.get("name") != "feedback"


def is_status(f):
    return f["type"] in (2, 24) and "mode" in f


def is_reaction(f):
    """A damping (type 1, kp = 0) or stop (type 4) frame from the daemon."""
    return from_daemon(f) and (f["type"] == 4 or (f["type"] == 1 and f.get("kp") == 0))


def daemon_cycles_between(frames, t_from, t_to):
    """How many loop cycles the daemon ran between two capture times, counted from its own
    frames (type-1 commands to motor 1, one per cycle): a host stall stalls this count too, so a
    bound on it is never a bound on wall time."""
    return sum(1 for f in frames if f["type"] == 1 and f.get("motor") == 1 and
               from_daemon(f) and t_from <= f["t"] < t_to)


# How far a commanded pose decoded from the bus may be off the daemon's: each motor's position
# field resolves 8π / 65535 = 0.38 mrad, and the three through the FK make up to a few mrad.
POSE_STEP_SLACK = 0.006  # rad


def pose_step_bound(config):
    """The most the commanded pose may move in one cycle: the shaper's rate limit over a period
    (a late cycle advances it by one period only), plus the bus's resolution."""
    return config.data["limits"]["max_velocity"] * config.period + POSE_STEP_SLACK


def limit_check(config, bus, radius=0.7, pose_rate=False, cross_check=False):
    """The C++ check of every commanded pose in the capture; returns how many it checked. With
    pose_rate, also every step of the commanded pose from one cycle to the next within
    pose_step_bound (the rate limit, on the bus). With cross_check, every pose it checked is
    also solved by independent_fk (no code shared with the daemon) and must agree."""
    capture = bus.caught_up().save(bus.workdir.file("limit-check.log"))  # kept with the logs
    poses = bus.workdir.file("limit-check-poses.txt")
    argv = [LIMIT_CHECK] + (["--poses", poses] if cross_check else []) + [
        config.path, capture, str(radius)]
    if pose_rate:
        argv.append(str(pose_step_bound(config)))
    result = subprocess.run(argv, capture_output=True, text=True)
    assert result.returncode == 0, "a commanded pose on the bus is outside the limit%s: %s%s" % (
        " or moved faster than the rate limit" if pose_rate else "", result.stdout, result.stderr)
    print("kit: the bus's %s" % result.stdout.splitlines()[-1])
    checked = int(result.stdout.split()[0])
    if cross_check:
        assert_independent_fk_agrees(config, capture, poses, radius, checked)
    return checked


FK_AGREEMENT = 1e-7  # rad: both solve the same equations to far below this


def assert_independent_fk_agrees(config, capture, poses_file, radius, checked):
    with open(capture) as f:
        theirs = independent_fk.poses(config.data, f.read().splitlines())
    with open(poses_file) as f:
        ours = {int(l.split()[0]): [float(x) for x in l.split()[1:]] for l in f if l.strip()}
    assert len(ours) == checked, "bus_limit_check wrote %d poses and counted %d" % (
        len(ours), checked)
    assert [i for i, _ in theirs] == sorted(ours), (
        "the independent FK and bus_limit_check checked different frames")
    worst = 0.0
    for index, rpy in theirs:
        assert rpy is not None, "the independent FK found no pose after line %d" % index
        assert math.hypot(rpy[0], rpy[1]) < radius, (
            "the independent FK puts line %d outside the limit: %s" % (index, rpy))
        mine = ours[index]
        diff = max(abs(rpy[0] - mine[0]), abs(rpy[1] - mine[1]),
                   abs(math.remainder(rpy[2] - mine[2], 2 * math.pi)))
        assert diff < FK_AGREEMENT, "line %d: the daemon's FK gives %s, the independent %s" % (
            index, mine, rpy)
        worst = max(worst, diff)
    print("kit: an independent FK agrees with the bus check on %d poses (largest difference "
          "%.1e rad)" % (len(theirs), worst))


def ctl(*args, check=False, timeout=120):
    """bytewristctl ARGS...; returns the CompletedProcess (text)."""
    result = subprocess.run([CTL] + [str(a) for a in args], capture_output=True, text=True,
                            timeout=timeout)
    if check:
        assert result.returncode == 0, "bytewristctl %s exited %d: %s" % (
            " ".join(map(str, args)), result.returncode, result.stderr)
    return result


def bus_floor_run(path, rate, seconds, out):
    """The bus baseline (a bus-floor binary, not part of the project: the least a 4-call cycle
    against batched drives costs here): `bus-floor drives` and `bus-floor loop RATE SECONDS` on
    vcan0; its one result line. Run where the daemon runs, in the same session, before it."""
    with open(os.path.join(out, "bus-floor-drives-%g.log" % rate), "wb") as log:
        drives = subprocess.Popen([path, "drives"], stdout=log, stderr=subprocess.STDOUT,
                                  stdin=subprocess.DEVNULL)
    try:
        time.sleep(0.5)
        loop = subprocess.run([path, "loop", "%g" % rate, str(seconds)], capture_output=True,
                              text=True, timeout=seconds * 10 + 30)
        return (loop.stdout + loop.stderr).strip()
    finally:
        drives.send_signal(signal.SIGTERM)
        drives.wait()
