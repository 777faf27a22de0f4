"""A polite client's status round trip while other clients load the socket (docs/PERFORMANCE.md).

  tools/vcan-run -- /usr/bin/python3 bench/fair_load.py [--daemon PATH]... [--seconds S]

For each daemon (default: BUILD's bytewristd; give --daemon more than once to compare builds in
one run, on the same guest): the emulated drives on vcan0 and that daemon at the shipped config
and rate (the system kit), enabled, holding; then two phases of S seconds each (default 20):
  no load:  the polite client alone: a `status` request, its reply, 20 ms, again;
  load:     the same while 30 idle connections are open, 20 subscribers at 500 Hz never read,
            and one client floods `set` (it writes as fast as the socket takes, and reads the
            replies only so that it is not dropped); each of these a process of its own.
A subscriber that the daemon drops connects and subscribes again (counted), so the load stays.
A round trip not answered within 5 s counts as 5 s, and the polite client connects again.
Prints a Markdown row per daemon and phase: the round trips' count, p50, p99 and max, the sets the
flooder got answered, the subscribers' reconnects, the CPU share of the daemon's socket thread
(bw-socket) and the loop's overruns. It reports; it never
fails on a number."""

import argparse
import ctypes
import faulthandler
import math
import multiprocessing
import os
import select
import signal
import socket
import sys
import tempfile
import time

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(TOP, "tests", "system"))
import bytewrist_kit as kit  # noqa: E402

IDLE = 30
SUBSCRIBERS = 20
SUBSCRIBE_HZ = 500
POLITE_PAUSE = 0.020
# A round trip longer than this is counted as this long (and as unanswered), and the polite client
# connects again: a daemon that never answers still ends the phase.
GIVE_UP_S = 5.0


def connected(path):
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    sock.connect(path)
    return sock


def idle(path, _counter):
    sock = connected(path)  # noqa: F841  (held open until the process is terminated)
    while True:
        signal.pause()


def subscriber(path, reconnects):
    """Subscribes and never reads; when the daemon hangs up, counts it and subscribes again."""
    while True:
        sock = connected(path)
        sock.sendall(b'{"cmd":"subscribe","hz":%d}\n' % SUBSCRIBE_HZ)
        poller = select.poll()
        poller.register(sock, select.POLLRDHUP)
        while not any(events & (select.POLLRDHUP | select.POLLHUP | select.POLLERR)
                      for _, events in poller.poll()):
            pass
        sock.close()
        with reconnects.get_lock():
            reconnects.value += 1


def flooder(path, answered):
    sock = connected(path)
    sock.setblocking(False)
    batch = b"".join(b'{"cmd":"set","rpy":[%.3f,0.0,0.0]}\n' % (0.01 * (i % 2)) for i in range(64))
    pending = b""
    while True:
        readable, writable, _ = select.select([sock], [sock], [])
        if readable:
            got = sock.recv(65536)
            if not got:
                return
            with answered.get_lock():
                answered.value += got.count(b"\n")
        if writable:
            pending = pending or batch
            try:
                pending = pending[sock.send(pending):]
            except BlockingIOError:
                pass


def round_trips(path, seconds):
    """The round trips and how many of them went unanswered within GIVE_UP_S."""
    samples, unanswered = [], 0
    until = time.monotonic() + seconds
    sock = None
    while time.monotonic() < until:
        if sock is None:
            sock = connected(path)
            sock.settimeout(GIVE_UP_S)
            reader = sock.makefile("rb")
        t = time.monotonic()
        try:
            sock.sendall(b'{"cmd":"status"}\n')
            if not reader.readline():
                raise SystemExit("fair_load: the daemon closed the polite client's connection")
            samples.append(time.monotonic() - t)
        except socket.timeout:
            samples.append(GIVE_UP_S)
            unanswered += 1
            sock.close()
            sock = None
        time.sleep(POLITE_PAUSE)
    if sock is not None:
        sock.close()
    return samples, unanswered


def socket_thread_seconds(pid):
    """CPU seconds (user + system) of the daemon's socket thread (bw-socket)."""
    for tid in os.listdir("/proc/%d/task" % pid):
        with open("/proc/%d/task/%s/stat" % (pid, tid)) as f:
            stat = f.read()
        if stat[stat.index("(") + 1:stat.rindex(")")] == "bw-socket":
            fields = stat[stat.rindex(")") + 2:].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return 0.0


def percentile(values, q):
    v = sorted(values)
    return v[max(1, math.ceil(q * len(v))) - 1]


def start_load(path):
    answered = multiprocessing.Value(ctypes.c_long, 0)
    reconnects = multiprocessing.Value(ctypes.c_long, 0)
    jobs = ([(idle, None)] * IDLE + [(subscriber, reconnects)] * SUBSCRIBERS +
            [(flooder, answered)])
    processes = [multiprocessing.Process(target=job, args=(path, counter), daemon=True)
                 for job, counter in jobs]
    for p in processes:
        p.start()
    return processes, answered, reconnects


def stop_load(processes):
    for p in processes:
        p.terminate()
    for p in processes:
        p.join(10)


def measure(name, daemon_path, seconds):
    kit.DAEMON = daemon_path
    work = kit.Workdir(tempfile.mkdtemp(prefix="bytewrist-fair-load."))
    config = kit.Config(work)
    emulator = kit.Emulator(work, config)
    daemon = kit.Daemon(work, config)
    try:
        client = daemon.client()
        reply = client.enable()
        if not reply.get("ok"):
            raise SystemExit("fair_load: enable refused: %s" % reply)
        rows = []
        for phase in ("no load", "load"):
            overruns = client.status()["loop"]["overruns"]
            processes, answered, reconnects = start_load(config.socket) if phase == "load" else (
                [], None, None)
            time.sleep(1.0 if processes else 0.0)  # every load process connected and going
            cpu, t = socket_thread_seconds(daemon.pid), time.monotonic()
            print("fair_load: %s, %s" % (name, phase), file=sys.stderr, flush=True)
            samples, unanswered = round_trips(config.socket, seconds)
            cpu = (socket_thread_seconds(daemon.pid) - cpu) / (time.monotonic() - t)
            flood = answered.value if answered else 0
            drops = reconnects.value if reconnects else 0
            stop_load(processes)
            overruns = client.status()["loop"]["overruns"] - overruns
            rows.append("| %s | %s | %d (%d) | %.1f | %.1f | %.1f | %s | %s | %.0f %% | %d |" % (
                name, phase, len(samples), unanswered, 1e3 * percentile(samples, 0.50),
                1e3 * percentile(samples, 0.99), 1e3 * max(samples),
                flood if processes else "—", drops if processes else "—", 100 * cpu, overruns))
        client.close()
        return rows
    finally:
        daemon.kill()
        emulator.kill()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--daemon", action="append", help="a bytewristd binary (repeatable)")
    parser.add_argument("--seconds", type=float, default=20.0)
    args = parser.parse_args()
    faulthandler.dump_traceback_later(8 * args.seconds + 120, repeat=True)  # where it hangs, if
    daemons = args.daemon or [kit.DAEMON]
    print("Machine: nproc %d, load average %s, %s." % (
        os.cpu_count(), " ".join(open("/proc/loadavg").read().split()[:3]),
        time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())))
    print("| daemon | phase | round trips (unanswered in %g s) | p50 (ms) | p99 (ms) | max (ms) |"
          " sets answered |" % GIVE_UP_S +
          " subscribers dropped | socket thread CPU | overruns |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for path in daemons:
        for row in measure(path, os.path.abspath(path), args.seconds):
            print(row, flush=True)


if __name__ == "__main__":
    main()
