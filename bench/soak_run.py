"""The part of bench/soak that runs on the bus (inside tools/vcan-run): the system kit's emulated
drives and daemon (tests/system/bytewrist_kit.py: the same start as the system tests), enabled and
following the circle streamed by `bytewristctl circle`, sampled every 5 s into OUT/soak.csv.

  soak_run.py OUT SECONDS RATE PRIORITY   the daemon at RATE Hz, SCHED_FIFO PRIORITY (0: normal
                                          scheduling, no memory locking); logs in OUT
Exits 1 when the run does not stay enabled, the stream ends early, or the daemon does not exit 0
on SIGTERM; bench/soak judges the samples.
"""

import os
import shutil
import signal
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "tests", "system"))
import bytewrist_kit as kit  # noqa: E402

COLUMNS = "t_s,state,cycles,overruns,reply_misses,rss_kb,fds,cpu_ticks"


class SoakFailed(Exception):
    pass


def process_sample(pid):
    """RSS (kB), open file descriptors and CPU ticks (utime + stime) of a process, from /proc."""
    with open("/proc/%d/status" % pid) as f:
        rss = next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))
    fds = len(os.listdir("/proc/%d/fd" % pid))
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()  # after "(comm)": field 3 is fields[0]
    return rss, fds, int(fields[11]) + int(fields[12])


def soak(work, config, out, seconds, rate):
    emulator, daemon, wrist = kit.start_wrist(work, config)
    circle = None
    try:
        # Revolutions enough to outlast the soak even where sampling is slow (each status call
        # takes seconds inside a loaded user-mode Linux); stopped by its PID at the end.
        def stream():
            return kit.Process([kit.CTL, "circle", "--mode", "stream", "--socket", config.socket,
                                "--radius", "0.5",
                                "--period", "4", "--rate", "200", "--approach", "1",
                                "--cycles", str(seconds + 4)], os.path.join(out, "circle.log"))
        circle = stream()
        stalls = 0
        # Paced by the daemon's own cycle count (its monotonic clock): inside user-mode Linux the
        # guest's wall clock and /proc/uptime were seen to fall far behind it.
        start = wrist.status()["loop"]["cycles"]
        with open(os.path.join(out, "soak.csv"), "w") as csv:
            print(COLUMNS, file=csv, flush=True)
            for t in range(5, seconds + 1, 5):
                while wrist.checked(wrist.status())["loop"]["cycles"] - start < t * rate:
                    time.sleep(0.5)
                if not circle.running() and len(wrist.stalls) > stalls:
                    circle.kill()  # refused during the stall's fault: streamed again
                    circle = stream()
                    stalls = len(wrist.stalls)
                if not circle.running():
                    raise SoakFailed("the setpoint stream (bytewristctl circle) ended early")
                rss, fds, cpu = process_sample(daemon.pid)
                s = wrist.checked(wrist.status())
                print("%d,%s,%d,%d,%d,%d,%d,%d" % (
                    t, s["state"], s["loop"]["cycles"], s["loop"]["overruns"],
                    s["bus"]["reply_misses"], rss, fds, cpu), file=csv, flush=True)
                if s["state"] != "enabled":
                    raise SoakFailed("the daemon left 'enabled' at %ds: state %s, fault %s" % (
                        t, s["state"], s.get("fault")))
        circle.kill()
        print("soak: the daemon's loop: %s" % wrist.timing(), file=sys.stderr)
        wrist.close()
        status = daemon.stop()
        if status != 0:
            raise SoakFailed("bytewristd exited %d on SIGTERM" % status)
    finally:
        if circle is not None:
            circle.kill()
        daemon.kill()
        emulator.kill()


def main(out, seconds, rate, priority):
    run = tempfile.mkdtemp(prefix="bytewrist-soak-run.")  # the socket and the recorder
    work = kit.Workdir(out)
    # The shipped timeouts, as in the system tests; a fault that a stall of the whole guest
    # explains is reported, cleared and the run goes on (kit.Wrist), any other fails the soak.
    config = kit.Config(work,
                        loop={"rate_hz": rate, "rt_priority": priority,
                              "lock_memory": priority > 0},
                        ipc={"socket": os.path.join(run, "wrist.sock")},
                        recorder={"path": os.path.join(run, "flight-recorder.csv")})
    try:
        soak(work, config, out, seconds, rate)
        return 0
    except (SoakFailed, AssertionError, kit.bytewrist_client.BytewristError) as e:
        print("soak: FAIL: %s" % e, file=sys.stderr)
        kit.print_log_tails(out, ("emu", "daemon", "circle"), 15)
        return 1
    finally:
        shutil.rmtree(run, ignore_errors=True)
        shutil.rmtree(work.fast, ignore_errors=True)


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # cleanup (finally) on SIGTERM too
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])))
