"""The system-kit part of bench/perf (tests/system/bytewrist_kit.py: the same configs, emulated
drives, daemon and bus capture as the system tests).

  perf_run.py config OUT NAME            OUT/NAME: the shipped config with this run's recorder path
                                         and start-up sized for a slow host (the host's loop runs)
  perf_run.py vcan OUT SECONDS RATE...   inside tools/vcan-run: bytewrist-emu, the loop timing
                                         table on vcan0 (bench/perf --inner-timing, into
                                         OUT/vcan-timing.md), then the real bytewristd at each RATE:
                                         OUT/vcan-daemon-RATE.{summary,writes,candump,log,...} for
                                         bench/setpoint-latency --report
It reports; it never fails on a number.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(TOP, "tests", "system"))
import bytewrist_kit as kit  # noqa: E402


def say(text):
    print("perf: " + text, file=sys.stderr, flush=True)


def perf_config(work, out, name, rate=500, **overrides):
    return kit.Config(work, name=name, **kit.merged({
        "loop": {"rate_hz": rate},
        "timeouts": {"feedback": 0.1, "motor_can_timeout": 0.5, "startup": 2.0},
        "recorder": {"path": os.path.join(out, "flight-recorder.csv")}}, overrides))


def cpu_ticks(pid):
    """utime + stime of a process, from /proc/PID/stat (after "(comm)": field 3 is fields[0])."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])


def loop_thread(pid):
    """The daemon's loop thread: its one thread with SCHED_FIFO (policy, field 41 of its stat, is 1)."""
    for tid in sorted(os.listdir("/proc/%d/task" % pid), key=int):
        try:
            with open("/proc/%d/task/%s/stat" % (pid, tid)) as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[38] == "1":
            return tid
    return None


def malloc_counts(path):
    """The malloc shim's report: {thread id: allocations}, empty when there is none."""
    try:
        with open(path) as f:
            return {p[0]: int(p[1]) for p in (line.split() for line in f) if len(p) >= 2}
    except OSError:
        return {}


def daemon_run(work, out, rate, steps):
    """The real daemon at RATE: setpoint-to-bus latency, reply misses, CPU, RSS, allocations."""
    prefix = os.path.join(out, "vcan-daemon-%d" % rate)
    config = perf_config(work, out, "daemon-%d.yaml" % rate, rate,
                         ipc={"socket": os.path.join(out, "daemon-%d.sock" % rate)})
    counts = prefix + ".malloc"
    shim = os.path.join(kit.BUILD, "bench", "libbytewrist-malloc-count.so")
    bus = kit.Bus(work)
    os.environ.update(BYTEWRIST_MALLOC_COUNT=counts,
                      LD_PRELOAD=shim if os.path.isfile(shim) else "")
    try:
        daemon = kit.Daemon(work, config, name="vcan-daemon-%d" % rate)
    finally:
        del os.environ["BYTEWRIST_MALLOC_COUNT"], os.environ["LD_PRELOAD"]
    try:
        wrist = kit.Wrist(daemon)
        try:
            wrist.wait_state("ready", timeout=40)
            wrist.client.enable()
        except (AssertionError, kit.bytewrist_client.RequestRefused) as e:
            say("enable refused at %d Hz: %s" % (rate, e))
        time.sleep(1)
        s0, cpu0, m0 = wrist.status(), cpu_ticks(daemon.pid), malloc_counts(counts)
        t0 = time.time()
        with open(prefix + ".client", "w") as log:
            client = subprocess.run(["/usr/bin/python3", os.path.join(TOP, "bench", "setpoint-latency"),
                                     "--socket", config.socket, "--steps", str(steps),
                                     "--log", prefix + ".writes"],
                                    stdout=log, stderr=subprocess.STDOUT)
        if client.returncode != 0:
            say("the setpoint client failed at %d Hz (see %s.client)" % (rate, prefix))
        t1 = time.time()
        s1, cpu1 = wrist.status(), cpu_ticks(daemon.pid)
        time.sleep(1.2)  # one more report from the malloc counter
        m1 = malloc_counts(counts)
        with open("/proc/%d/status" % daemon.pid) as f:
            rss = next(line.split()[1] for line in f if line.startswith("VmRSS:"))
        fds = len(os.listdir("/proc/%d/fd" % daemon.pid))
        tid = loop_thread(daemon.pid)
        wrist.close()
    finally:
        daemon.kill()
        bus.stop()
    bus.save(prefix + ".candump")
    for name, status in (("status0", s0), ("status1", s1)):
        with open("%s.%s" % (prefix, name), "w") as f:
            f.write(json.dumps(status, separators=(",", ":")) + "\n")
    lines = [
        "rate %d" % rate,
        "window_s %s" % (t1 - t0),
        "cycles0 %d" % s0["loop"]["cycles"],
        "cycles1 %d" % s1["loop"]["cycles"],
        "misses0 %d" % s0["bus"]["reply_misses"],
        "misses1 %d" % s1["bus"]["reply_misses"],
        "overruns0 %d" % s0["loop"]["overruns"],
        "overruns1 %d" % s1["loop"]["overruns"],
        "stalls0 %d" % s0["loop"].get("stalls", 0),
        "stalls1 %d" % s1["loop"].get("stalls", 0),
        "cpu_ticks %d clk_tck %d" % (cpu1 - cpu0, os.sysconf("SC_CLK_TCK")),
        "rss_kb %s fds %d loop_tid %s" % (rss, fds, tid or "none"),
        "malloc0 %s" % m0.get(tid, ""),
        "malloc1 %s" % m1.get(tid, ""),
        "malloc_all0 %d" % sum(m0.values()),
        "malloc_all1 %d" % sum(m1.values()),
    ]
    with open(prefix + ".summary", "w") as f:
        f.write("\n".join(lines) + "\n")


def vcan(out, seconds, rates):
    work = kit.Workdir(out)
    bus_floor = os.environ.get("BUS_FLOOR")
    if bus_floor:  # the bus baseline first, in this same guest
        with open(os.path.join(out, "vcan-bus-floor.txt"), "w") as f:
            for rate in rates:
                say("bus-floor at %d Hz, %d s" % (rate, seconds))
                f.write(kit.bus_floor_run(bus_floor, rate, seconds, out) + "\n")
    try:
        config = perf_config(work, out, "vcan.yaml")
        emulator = kit.Emulator(work, config, name="vcan-emu")
        try:
            # cyclictest and the loop on vcan0 against these drives: bench/perf's timing table.
            with open(os.path.join(out, "vcan-timing.md"), "w") as table:
                timing = subprocess.run(["bash", os.path.join(TOP, "bench", "perf"),
                                         "--inner-timing", "--build", kit.BUILD,
                                         "--seconds", str(seconds), "--out", out], stdout=table)
            if timing.returncode != 0:
                say("the timing table on vcan0 did not finish (bench/perf exited %d)" %
                    timing.returncode)
            for rate in rates:
                try:
                    daemon_run(work, out, rate, seconds * 5)
                except (AssertionError, kit.bytewrist_client.BytewristError) as e:
                    say("the daemon run at %d Hz failed: %s" % (rate, e))
        finally:
            emulator.kill()
    finally:
        shutil.rmtree(work.fast, ignore_errors=True)


def main(argv):
    if len(argv) in (3, 4) and argv[0] == "config":
        work = kit.Workdir(argv[1])
        perf_config(work, argv[1], argv[2], *(int(r) for r in argv[3:]))
        shutil.rmtree(work.fast, ignore_errors=True)
        return 0
    if len(argv) >= 4 and argv[0] == "vcan":
        vcan(argv[1], int(argv[2]), [int(r) for r in argv[3:]])
        return 0
    sys.exit(__doc__)


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # cleanup (finally) on SIGTERM too
    sys.exit(main(sys.argv[1:]))
