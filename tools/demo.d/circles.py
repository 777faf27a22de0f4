"""The part of tools/demo.d/run that drives the bus: the system kit's emulated drives and daemon
(tests/system/bytewrist_kit.py: the same start as the system tests) with the shipped config, then
the paper's circle (radius 0.68 rad) at periods 4, 2, 1 and 0.5 s, each in both modes of
`bytewristctl circle` (trajectory: chunked time-stamped trajectories; stream: a set per point at
200 Hz, the paper's method), recorded by the verb.

  circles.py OUT   recordings OUT/circle-<T>s-<mode>.csv; logs OUT/emu.log, OUT/daemon.log,
                   OUT/ctl.log; the config used OUT/demo.yaml, its changes from the shipped one
                   OUT/config-changes.txt
The shipped config's timing unchanged, natively and inside user-mode Linux alike; with
BYTEWRIST_DEMO_ADAPTER=robstride-usb over the emulated USB-CAN module instead, natively, at 250 Hz.
"""

import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "tests", "system"))
import bytewrist_kit as kit  # noqa: E402

# (period s, cycles): about 8 s of circling each, the first period of which the report leaves out.
RUNS = ((4, 3), (2, 4), (1, 8), (0.5, 16))
# Each period in both of the verb's modes, the daemon-timed one first.
MODES = ("trajectory", "stream")
# A circle is run again after a fault that a stall of the whole host explains (kit.Wrist reports
# and clears it); more attempts than this are a failure.
ATTEMPTS = 3


class DemoFailed(Exception):
    pass


def say(text):
    print("demo: " + text, file=sys.stderr, flush=True)


def flattened(overrides, prefix=""):
    """'section.key: value' for every leaf of nested overrides, as the report lists them."""
    for key, value in overrides.items():
        if isinstance(value, dict):
            yield from flattened(value, prefix + key + ".")
        else:
            yield "%s%s: %s" % (prefix, key, str(value).lower() if isinstance(value, bool) else value)


# BYTEWRIST_DEMO_ADAPTER=robstride-usb: the drives behind the emulated USB-CAN module (a pty),
# at the highest rate the module holds (docs/adapters.md), with a margin covering its cycle.
ADAPTER = os.environ.get("BYTEWRIST_DEMO_ADAPTER", "")
MODULE_RATE_HZ, MODULE_MARGIN = 250, 0.03


def module_device(run):
    return os.path.join(run, "ttyRS")


def demo_config(work, out, run):
    overrides = {"recorder": {"path": os.path.join(out, "flight-recorder.csv")},
                 "ipc": {"socket": os.path.join(run, "bytewrist.sock")}}
    if ADAPTER == "robstride-usb":
        overrides.update({"can": {"interface": "robstride-usb:" + module_device(run)},
                          "loop": {"rate_hz": MODULE_RATE_HZ},
                          "workspace": {"margin": MODULE_MARGIN}})
    changes = list(flattened(overrides))
    config = kit.Config(work, name="demo.yaml", **overrides)
    with open(os.path.join(out, "config-changes.txt"), "w") as f:
        f.write("\n".join(changes) + "\n")
    say("config: %s with %s" % (os.path.join(kit.SRC, "config", "bytewrist.yaml"), " ".join(changes)))
    return config


def wait_ready(wrist):
    """Ready, or fault; a fault that latches in the first seconds of ready (before anything moved)
    is shown and cleared once, as an operator would; clear-fault is refused while the cause
    persists, so this cannot paper over a fault that is still there."""
    state = lambda: wrist.wait_status(lambda s: s["state"] in ("ready", "fault"),
                                      "ready (or a fault)", timeout=60)
    status = state()
    try:
        status = wrist.wait_status(lambda s: s["state"] != "ready", "a fault in ready", timeout=3)
    except AssertionError:
        pass  # still ready
    if status["state"] == "fault":
        say("bytewristd latched a fault before the first enable: %s" % status["fault"])
        say("clearing it once, as an operator would: bytewristctl clear-fault")
        try:
            wrist.client.clear_fault()
        except kit.bytewrist_client.RequestRefused:
            raise DemoFailed("clear-fault was refused: the cause is still present")
        status = state()
    if status["state"] != "ready":
        raise DemoFailed("bytewristd did not become ready (state: '%s')" % status["state"])


def stop(process, name):
    status = process.stop(timeout=20)
    if status != 0:
        raise DemoFailed("%s (pid %d) did not stop cleanly on SIGTERM: status %d" % (
            name, process.pid, status))


def circle(wrist, config, ctl_log, out, period, cycles, mode):
    """One recorded circle, run again after a fault that a host stall explains."""
    for attempt in range(1, ATTEMPTS + 1):
        say("circle: radius 0.68 rad, period %g s, %d cycles, mode %s" % (period, cycles, mode))
        run = subprocess.run([kit.CTL, "circle", "--socket", config.socket, "--radius", "0.68",
                              "--period", "%g" % period, "--cycles", str(cycles), "--mode", mode,
                              "--record", os.path.join(out, "circle-%gs-%s.csv" % (period, mode))],
                             stdout=subprocess.DEVNULL, stderr=ctl_log)
        stalls = len(wrist.stalls)
        wrist.assert_enabled()  # a real fault fails here; a stall's is cleared
        if len(wrist.stalls) > stalls:
            say(wrist.stalls[-1])
        if run.returncode == 0 and len(wrist.stalls) == stalls:
            return
        if attempt == ATTEMPTS:
            raise DemoFailed("circle at period %g s in mode %s failed" % (period, mode))
        say("running the circle at period %g s in mode %s again" % (period, mode))


def demo(work, out, ctl_log, run):
    config = demo_config(work, out, run)
    emulator = daemon = None
    try:
        # BYTEWRIST_DEMO_EMU_ARGS: more options for bytewrist-emu, e.g. "--load platform".
        emu_args = shlex.split(os.environ.get("BYTEWRIST_DEMO_EMU_ARGS", ""))
        emulator = kit.Emulator(work, config, args=emu_args,
                                adapter_pty=module_device(run) if ADAPTER else None)
        say("emulated motors up (pid %d)%s" % (emulator.pid,
                                               " with " + " ".join(emu_args) if emu_args else ""))
        daemon = kit.Daemon(work, config)
        wrist = kit.Wrist(daemon)
        wait_ready(wrist)
        say("bytewristd ready (pid %d)" % daemon.pid)
        try:
            wrist.enable()
        except kit.bytewrist_client.RequestRefused:
            raise DemoFailed("enable was refused")
        for period, cycles in RUNS:
            for mode in MODES:
                circle(wrist, config, ctl_log, out, period, cycles, mode)
        wrist.disable()
        s = wrist.status()
        say("after the run: state %s, fault %s; %s" % (s["state"], s["fault"], wrist.timing(s)))
        wrist.close()
        stop(daemon, "bytewristd")
        stop(emulator, "bytewrist-emu")
        say("stopped cleanly")
    finally:
        for process in (daemon, emulator):
            if process is not None:
                process.kill()


def main(out):
    run = tempfile.mkdtemp(prefix="bytewrist-demo.")  # the socket
    work = kit.Workdir(out)
    try:
        with open(os.path.join(out, "ctl.log"), "w") as ctl_log:
            demo(work, out, ctl_log, run)
        return 0
    except (DemoFailed, AssertionError, kit.bytewrist_client.BytewristError) as e:
        say(str(e))
        kit.print_log_tails(out, ("emu", "daemon", "ctl"), 20)
        return 1
    finally:
        shutil.rmtree(run, ignore_errors=True)
        shutil.rmtree(work.fast, ignore_errors=True)


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # cleanup (finally) on SIGTERM too
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
