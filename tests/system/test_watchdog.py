"""The systemd watchdog fed by the loop's progress, not by a clock: with an sd_notify sink (a
datagram socket as NOTIFY_SOCKET, WATCHDOG_USEC set), the daemon pings WATCHDOG=1 while its loop
cycles; when only the loop thread is stopped (ptrace on its thread alone: the socket thread and
the main thread run on and still answer), the pings stop; when the loop runs again, they resume."""

import ctypes
import os
import socket
import time

import bytewrist_kit as kit

PTRACE_DETACH, PTRACE_SEIZE, PTRACE_INTERRUPT = 17, 0x4206, 0x4207
WATCHDOG_USEC = 1000000  # the daemon checks every half of it


def ptrace(request, tid):
    libc = ctypes.CDLL(None, use_errno=True)
    libc.ptrace.argtypes = [ctypes.c_long, ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p]
    if libc.ptrace(request, tid, None, None) != 0:
        raise OSError(ctypes.get_errno(), "ptrace(%#x, %d)" % (request, tid))


def drain(sink):
    sink.setblocking(False)
    try:
        while True:
            sink.recv(4096)
    except BlockingIOError:
        pass
    sink.setblocking(True)


def pings(sink, seconds, enough=None):
    """The WATCHDOG=1 datagrams that came in `seconds` (or, with `enough`, once that many came)."""
    count, end = 0, time.monotonic() + seconds
    while time.monotonic() < end and (enough is None or count < enough):
        sink.settimeout(max(0.01, end - time.monotonic()))
        try:
            count += b"WATCHDOG=1" in sink.recv(4096).split(b"\n")
        except socket.timeout:
            pass
    return count


def test_the_watchdog_pings_stop_while_only_the_loop_thread_is_stopped(workdir, config, emulator,
                                                                        daemon):
    c = config()
    emulator(c)
    sink = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sink.bind(workdir.file("notify.sock"))
    d = daemon(c, env={"NOTIFY_SOCKET": workdir.file("notify.sock"),
                       "WATCHDOG_USEC": str(WATCHDOG_USEC)})
    w = kit.Wrist(d)  # asserts the loop is the one SCHED_FIFO thread
    w.wait_state("ready", timeout=40)
    # Fed while at least half the cycles run: on a loaded host the guest may not give the loop
    # that for a while, so the pings are waited for, not counted over a fixed time.
    running = pings(sink, 30.0, enough=2)
    assert running >= 2, "%d pings in 30 s while the loop ran" % running

    loop_tid = next(t[3] for t in d.thread_scheduling() if t[1] == os.SCHED_FIFO)
    ptrace(PTRACE_SEIZE, loop_tid)
    try:
        ptrace(PTRACE_INTERRUPT, loop_tid)
        time.sleep(0.5)  # a ping of a check that may have begun before the stop
        drain(sink)
        cycles = w.status()["loop"]["cycles"]
        stopped = pings(sink, 3.0)
        s = w.status()  # the socket thread still answers: only the loop stopped
        assert s["loop"]["cycles"] == cycles, "the loop went on cycling: it was not stopped"
    finally:
        ptrace(PTRACE_DETACH, loop_tid)
    assert stopped == 0, "%d pings in 3 s with the loop stopped: a clock feeds the watchdog" % (
        stopped)
    again = pings(sink, 30.0, enough=2)
    assert again >= 2, "%d pings in 30 s after the loop ran again" % again
    assert w.status()["state"] == "ready"
    w.close()
    assert d.stop() == 0
    sink.close()
