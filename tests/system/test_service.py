"""bytewrist@left under a real systemd (252, PID 1 of a Debian guest in user-mode Linux, the .deb
of this build installed; service_guest.py): readiness, the status line, the socket's owner and
mode, restarts after a kill and a watchdog timeout, the bound on automatic restarts that never
locks the owner out, a clean stop that leaves every motor stopped (confirmed on the bus by
candump), a bad config, the interface lost and late, real time for the loop thread only, and the
live unit's security rating. Everything goes through the guest's systemctl, journalctl and
bytewristctl; bytewrist-emu stands in for the motors on the guest's vcan0."""

import json
import re
import time

import pytest

import bytewrist_kit as kit

UNIT = "bytewrist@left.service"
RESTART = "bytewrist-restart@left.service"
SOCKET = "/run/bytewrist/left.sock"
EMU = ("systemd-run --unit=bytewrist-emu --property=Restart=no /usr/bin/bytewrist-emu "
       "--config /etc/bytewrist/left.yaml --iface vcan0 --rt-priority 90")
CAPTURE = "/run/capture.log"
# The daemon's own line for each of its starts that opened the bus. (systemd's "Starting …" line of
# the first start after a journal cursor was missing from the window in some runs.)
STARTING = "starting on vcan0: motors 1, 2, 3"


@pytest.fixture(scope="module")
def guest(systemd_guest):
    g = systemd_guest
    g.run("useradd --no-create-home --shell /usr/sbin/nologin --groups bytewrist alice && "
          "useradd --no-create-home --shell /usr/sbin/nologin mallory")
    # The installed example, for the guest's emulated bus (where the emulator's frames are local),
    # at 200 Hz (the margin the config check asks for at that rate: max_velocity / rate_hz = 0.03).
    # This guest runs systemd, journald, candump and every tool the test calls on the one CPU of
    # a user-mode Linux where a system call costs ~40 us; at the shipped 500 Hz its loop overran
    # more than one cycle in ten, and the watchdog killed the daemon, as the unit says it must.
    # What is tested here is systemd's side; 500 Hz on the bus is the system suite's.
    g.run(r"sed -e 's/^\(  interface:\) can0 .*/\1 vcan0/' "
          r"-e 's/^\(  local_frames:\) foreign .*/\1 trusted/' "
          r"-e 's/^\(  rate_hz:\) 500 /\1 200 /' -e 's/^\(  margin:\) 0.02 /\1 0.03 /' "
          "/etc/bytewrist/example.yaml >/etc/bytewrist/left.yaml && "
          "grep -q '^  rate_hz: 200 ' /etc/bytewrist/left.yaml && "
          "grep -q '^  margin: 0.03 ' /etc/bytewrist/left.yaml && "
          "grep -q '^  local_frames: trusted' /etc/bytewrist/left.yaml && bytewristctl check-config "
          "/etc/bytewrist/left.yaml")
    return g


class Window:
    """What the journal says from the start of a test on."""

    def __init__(self, g):
        self.g = g
        shown = g.run("journalctl --show-cursor -n 0 -q").output
        self.cursor = re.search(r"-- cursor: (\S+)", shown).group(1)

    def text(self, unit=None):
        units = " ".join("-u " + u for u in ([unit] if isinstance(unit, str) else unit or []))
        return self.g.run("journalctl --no-pager -o cat --after-cursor='%s' %s" %
                          (self.cursor, units)).output


@pytest.fixture
def wrist(guest):
    """Each test: the emulated motors running, vcan0 up, no failed unit, the restart counter
    cleared; afterwards the wrist is stopped."""
    guest.run("ip link show vcan0 >/dev/null 2>&1 || ip link add dev vcan0 type vcan; "
              "ip link set dev vcan0 up")
    start_motors(guest)
    guest.run("systemctl reset-failed 'bytewrist*' || true")
    yield guest
    guest.run("systemctl stop %s %s capture; systemctl kill --signal=CONT bytewrist-emu; "
              "systemctl reset-failed 'bytewrist*' || true" % (UNIT, RESTART), check=False)


def start_motors(g):
    g.run("systemctl is-active --quiet bytewrist-emu || { systemctl reset-failed bytewrist-emu "
          "2>/dev/null; %s; }" % EMU)
    this_run = g.run("systemctl show -p InvocationID --value bytewrist-emu").output.strip()
    kit.wait_until(lambda: "emulating" in g.run("journalctl -o cat _SYSTEMD_INVOCATION_ID=%s" %
                                                this_run).output,
                   "bytewrist-emu to come up in the guest")


def stop_motors(g):
    g.run("systemctl stop bytewrist-emu; systemctl reset-failed bytewrist-emu || true", check=False)


def show(g, unit=UNIT):
    props = "ActiveState SubState StatusText MainPID ExecMainStatus Result NRestarts".split()
    out = g.run("systemctl show %s %s" % (unit, " ".join("-p " + p for p in props))).output
    return dict(line.split("=", 1) for line in out.splitlines() if "=" in line)


def wait_show(g, predicate, what, timeout=60, unit=UNIT):
    def check():
        s = show(g, unit)
        return s if predicate(s) else None
    try:
        return kit.wait_until(check, what, timeout=timeout, interval=0.3)
    except AssertionError as e:
        raise AssertionError("%s; last: %s" % (e, show(g, unit)))


def ready(s):
    return s["ActiveState"] == "active" and s["StatusText"].startswith("ready")


def ctl(g, user, *args, check=True):
    return g.as_user(user, "bytewristctl --socket %s %s" % (SOCKET, " ".join(args)), check=check)


def status(g):
    return json.loads(ctl(g, "alice", "status", "--json").output)


def enable_and_move(g):
    ctl(g, "alice", "enable")
    ctl(g, "alice", "set", "0.1", "0.05", "0")
    kit.wait_until(lambda: kit.pose_error(status(g)["rpy_meas"], [0.1, 0.05, 0]) < 0.03,
                   "the wrist to reach the setpoint", timeout=60, interval=0.3)


def start_capture(g):
    g.run("rm -f %s; systemd-run --unit=capture sh -c 'exec candump -L -d -r 8000000 vcan0 >%s'"
          % (CAPTURE, CAPTURE))
    kit.wait_until(lambda: g.run("cansend vcan0 123#00 && grep -c '123#00' %s" % CAPTURE,
                                 check=False).returncode == 0, "candump to record")


def captured_frames(g):
    g.run("systemctl stop capture; cp %s /test/capture.log" % CAPTURE)
    text = g.file("/test/capture.log")
    assert "DROPCOUNT" not in text, "candump lost frames: what it shows is not the bus"
    lines = [l for l in text.splitlines() if re.search(r" [0-9A-F]{8}#", l)]
    return [f for f in kit.decode(lines) if f is not None]


def restarted_into_ready(g, old_pid, what):
    s = wait_show(g, lambda s: ready(s) and s["MainPID"] not in ("0", old_pid), what, timeout=90)
    modes = [m["mode"] for m in status(g)["motors"]]
    assert modes == ["reset"] * 3, "after the restart the motors are %s, not in reset" % modes
    return s


def test_start_is_active_once_the_motors_are_found_and_the_status_line_follows_the_state(wrist):
    g = wrist
    journal = Window(g)
    g.run("systemctl start %s" % UNIT, timeout=60)  # Type=notify: returns at READY=1
    s = show(g)
    assert (s["ActiveState"], s["SubState"]) == ("active", "running"), s
    assert s["StatusText"].startswith("ready"), s
    text = journal.text(UNIT)
    for motor in (1, 2, 3):
        assert "motor id %d: run_mode was" % motor in text, text
    ctl(g, "alice", "enable")
    wait_show(g, lambda s: s["StatusText"].startswith("enabled"), "STATUS=enabled")
    ctl(g, "alice", "disable")
    wait_show(g, lambda s: s["StatusText"].startswith("ready"), "STATUS=ready after disable")


def test_the_socket_belongs_to_the_group_and_refuses_a_user_outside_it(wrist):
    g = wrist
    g.run("systemctl start %s" % UNIT, timeout=60)
    assert g.run("stat -c '%%U:%%G %%a' %s" % SOCKET).output.split() == ["bytewrist:bytewrist",
                                                                        "660"]
    refused = ctl(g, "mallory", "status", check=False)
    assert refused.returncode == 3 and "Permission denied" in refused.output, refused
    enable_and_move(g)  # a member of the group drives the wrist


def signalled_while_moving(g, signal):
    """Starts, enables and moves the wrist, sends `signal` to the daemon and waits for its
    restart into ready; the journal of the unit and its restart since the start."""
    journal = Window(g)
    g.run("systemctl start %s" % UNIT, timeout=60)
    enable_and_move(g)
    pid = show(g)["MainPID"]
    g.run("systemctl kill --signal=%s %s" % (signal, UNIT))
    restarted_into_ready(g, pid, "the restart after SIG%s" % signal)
    return journal.text([UNIT, RESTART])


def test_kill_9_restarts_the_daemon_into_ready_with_the_motors_in_reset(wrist):
    text = signalled_while_moving(wrist, "KILL")
    assert "Main process exited, code=killed, status=9/KILL" in text, text
    assert text.count(STARTING) == 2, text


def test_a_stopped_loop_trips_the_watchdog_and_the_daemon_comes_back_ready(wrist):
    text = signalled_while_moving(wrist, "STOP")
    assert "Watchdog timeout (limit 2s)!" in text, text


def test_the_owner_can_always_start_the_wrist_after_automatic_restarts(wrist):
    g = wrist
    journal = Window(g)
    g.run("systemctl start %s" % UNIT, timeout=60)
    for signal in ("KILL", "STOP"):  # two automatic restarts
        pid = show(g)["MainPID"]
        g.run("systemctl kill --signal=%s %s" % (signal, UNIT))
        restarted_into_ready(g, pid, "the restart after SIG%s" % signal)
    for _ in range(3):  # then the owner, within the same minute
        g.run("systemctl restart %s" % UNIT, timeout=60)
        assert ready(show(g)), show(g)
    text = journal.text([UNIT, RESTART])
    assert "start-limit-hit" not in text and "too often" not in text, text
    assert text.count(STARTING) == 6, text


def test_automatic_restarts_end_after_three_and_the_owners_start_still_works(wrist):
    g = wrist
    journal = Window(g)
    stop_motors(g)  # every start-up fails: motor 1 does not answer
    assert g.run("systemctl start %s" % UNIT, timeout=60, check=False).returncode != 0

    def gave_up():
        return "Start request repeated too quickly" in journal.text(RESTART)
    kit.wait_until(gave_up, "the restart unit to reach its start limit", timeout=120,
                   interval=1)
    text = journal.text([UNIT, RESTART])
    assert text.count(STARTING) == 4, "1 start by the owner and 3 automatic: %s" % text
    assert "did not answer the device-ID request" in text, text
    assert show(g)["ActiveState"] == "failed"
    start_motors(g)
    g.run("systemctl start %s" % UNIT, timeout=60)  # the owner: never refused
    assert ready(show(g)), show(g)


def test_stop_while_enabled_exits_0_with_every_motor_stopped_on_the_bus(wrist):
    g = wrist
    journal = Window(g)
    g.run("systemctl start %s" % UNIT, timeout=60)
    enable_and_move(g)
    start_capture(g)
    g.run("systemctl stop %s" % UNIT, timeout=60)
    s = show(g)
    assert (s["ActiveState"], s["Result"], s["ExecMainStatus"]) == ("inactive", "success", "0"), s
    assert "all motors stopped; exiting" in journal.text(UNIT)
    frames = captured_frames(g)
    for motor in (1, 2, 3):
        mine = [f for f in frames if f.get("motor") == motor]
        sent = [f for f in mine if kit.from_daemon(f)]
        assert sent and sent[-1]["type"] == 4, "motor %d: the daemon's last frame is %s" % (
            motor, sent[-1] if sent else None)
        after = [f for f in mine if f["t"] >= sent[-1]["t"] and kit.is_status(f)]
        assert after and after[-1]["mode"] == "reset", "motor %d did not report reset: %s" % (
            motor, after[-1:] or mine[-3:])


def test_a_bad_config_exits_78_and_is_not_restarted(wrist):
    g = wrist
    journal = Window(g)
    g.run("sed 's/^  rate_hz: 200 /  rate_hz: -5 /' /etc/bytewrist/left.yaml "
          ">/etc/bytewrist/bad.yaml && grep -q 'rate_hz: -5' /etc/bytewrist/bad.yaml")
    try:
        assert g.run("systemctl start bytewrist@bad", timeout=60, check=False).returncode != 0
        s = show(g, "bytewrist@bad.service")
        assert s["ExecMainStatus"] == "78", s
        kit.wait_until(lambda: "bytewrist-restart@bad.service" in journal.text(), "OnFailure=")
        time.sleep(5)  # longer than the restart unit's 2 s
        text = journal.text(["bytewrist@bad.service", "bytewrist-restart@bad.service"])
        assert ("not restarting bytewrist@bad.service: it exited 78, a bad configuration"
                in text), text
        assert text.count("status=78/CONFIG") == 1, "the daemon ran more than once: %s" % text
        assert "loop.rate_hz" in text, text
    finally:
        g.run("rm /etc/bytewrist/bad.yaml; systemctl reset-failed 'bytewrist*@bad.service'",
              check=False)


def stopped_with_silent_motors(g, journal):
    """Starts the wrist, moves it, silences every motor and stops the unit: the unit's properties
    right after the stop, returned once its OnFailure= restart unit has had time to act."""
    g.run("systemctl start %s" % UNIT, timeout=60)
    enable_and_move(g)
    g.run("systemctl kill --signal=STOP bytewrist-emu")  # every motor silent
    try:
        g.run("systemctl stop %s" % UNIT, timeout=60, check=False)
        s = show(g)
        kit.wait_until(lambda: RESTART in journal.text(), "OnFailure=: %s" % s)
        time.sleep(5)  # longer than the restart unit's 2 s
    finally:
        g.run("systemctl kill --signal=CONT bytewrist-emu")
    return s


def assert_not_restarted(g, journal, because):
    """The restart unit said why it did not restart the wrist, and the wrist started only once."""
    text = journal.text([UNIT, RESTART])
    assert "not restarting bytewrist@left.service: " + because in text, text
    assert text.count(STARTING) == 1 and show(g)["ActiveState"] != "active", text
    return text


def test_a_stop_whose_motors_do_not_confirm_it_exits_2_and_is_not_restarted(wrist):
    g = wrist
    journal = Window(g)
    s = stopped_with_silent_motors(g, journal)
    assert s["ExecMainStatus"] == "2", s
    text = assert_not_restarted(g, journal, "it exited 2, a stop whose motors did not confirm it")
    assert "no reset status confirmed the stop of" in text, text


def test_a_stop_that_outlasts_its_timeout_is_not_undone_by_the_restart(wrist):
    # A stop that outlasts TimeoutStopSec (here 300 ms, and motors that never confirm the stop) is
    # ended by SIGKILL and the unit fails with result "timeout"; the owner asked for the stop, so
    # nothing restarts it. (A SIGSTOPped daemon would not do: systemd sends SIGCONT after SIGTERM.)
    g = wrist
    journal = Window(g)
    dropin = "/run/systemd/system/%s.d" % UNIT
    g.run("mkdir -p %s && printf '[Service]\\nTimeoutStopSec=300ms\\n' >%s/stop.conf && "
          "systemctl daemon-reload" % (dropin, dropin))
    try:
        s = stopped_with_silent_motors(g, journal)
    finally:
        g.run("rm -rf %s && systemctl daemon-reload" % dropin)
    assert s["Result"] == "timeout", s
    assert_not_restarted(g, journal, "it was being stopped and outlasted its stop timeout")


def test_a_stop_in_the_two_seconds_before_a_restart_is_not_undone(wrist):
    g = wrist
    journal = Window(g)
    g.run("systemctl start %s" % UNIT, timeout=60)
    g.run("systemctl kill --signal=KILL %s && sleep 0.5 && systemctl stop %s" % (UNIT, UNIT))
    time.sleep(6)  # the restart would have come 2 s after the kill
    s = show(g)
    assert s["ActiveState"] != "active", s
    text = journal.text([UNIT, RESTART])
    assert text.count(STARTING) == 1, "the owner's stop was undone: %s" % text


def test_taking_the_interface_down_latches_interface_lost(wrist):
    g = wrist
    g.run("systemctl start %s" % UNIT, timeout=60)
    enable_and_move(g)
    try:
        g.run("ip link set dev vcan0 down")
        s = kit.wait_until(lambda: (lambda s: s if s["fault"] else None)(status(g)),
                           "a fault after vcan0 went down", interval=0.3)
        assert "interface_lost" in json.dumps(s["fault"]), s["fault"]
        wait_show(g, lambda s: s["StatusText"].startswith("fault"), "STATUS=fault")
    finally:
        g.run("ip link set dev vcan0 up")


def test_only_the_loop_thread_runs_at_sched_fifo_as_the_service_user(wrist):
    g = wrist
    g.run("systemctl start %s" % UNIT, timeout=60)
    pid = show(g)["MainPID"]
    threads = [l.split() for l in g.run("ps -L -o cls=,rtprio=,user= -p %s" % pid)
               .output.splitlines()]
    assert len(threads) >= 2, threads
    fifo = [t for t in threads if t[0] == "FF"]
    assert len(fifo) == 1 and fifo[0][1] == "80", threads
    assert {t[2] for t in threads} == {"bytewrist"}, threads


def test_the_live_unit_and_its_restart_are_rated_at_most_2_5_by_systemd_analyze_security(wrist):
    g = wrist
    g.run("systemctl start %s" % UNIT, timeout=60)
    for unit in (UNIT, RESTART):
        rated = g.run("systemd-analyze security --no-pager %s" % unit, timeout=120).output
        exposure = re.search(r"Overall exposure level for %s: ([0-9.]+)" % re.escape(unit), rated)
        assert exposure and float(exposure.group(1)) <= 2.5, rated
        print("systemd-analyze security (live): %s" % exposure.group(0))


def test_an_instance_started_before_its_interface_waits_for_it(wrist):
    g = wrist
    journal = Window(g)
    stop_motors(g)
    g.run("ip link del dev vcan0")
    try:
        g.run("systemctl start --no-block %s" % UNIT)
        s = wait_show(g, lambda s: s["StatusText"].startswith(
            "waiting up to 20 s for CAN interface vcan0"), "STATUS=waiting for vcan0")
        assert s["ActiveState"] == "activating", s
        g.run("ip link add dev vcan0 type vcan")  # there, but down: the daemon goes on waiting
        wait_show(g, lambda s: "interface 'vcan0' is down" in s["StatusText"],
                  "STATUS=…interface 'vcan0' is down")
        start_motors(g)
        assert show(g)["ActiveState"] == "activating", show(g)
    finally:
        g.run("ip link show vcan0 >/dev/null 2>&1 || ip link add dev vcan0 type vcan; "
              "ip link set dev vcan0 up")
    wait_show(g, ready, "ready once vcan0 is up")
    text = journal.text([UNIT, RESTART])
    assert text.count(STARTING) == 1, "the late interface cost a start: %s" % text
    assert text.count("no CAN interface 'vcan0'") == 1, "it waited more than once: %s" % text
    assert "cannot open the CAN bus" not in text, text


def test_the_installed_example_names_the_robots_bus_can0(guest):
    example = guest.file("/etc/bytewrist/example.yaml")
    assert re.search(r"^  interface: can0\b", example, re.M), example
