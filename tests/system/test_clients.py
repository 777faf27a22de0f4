"""Programs outside the tree command the emulated wrist as a robot owner's would: the Python
package pip-installed into a virtual environment (blocking and asyncio), the out-of-tree C++
example built against the installed CMake package, and both through a forward of the socket over
TCP, the way a policy on another machine reaches it (socat stands in for `ssh -L`).

The virtual environment and the C++ example are made before this module by the CLI tests
python_package.sh and cpp_client_package.sh (ctest fixtures), outside the guest."""

import json
import os
import shutil
import socket
import subprocess

import pytest

import bytewrist_kit as kit

VENV_PYTHON = os.path.join(kit.BUILD, "python-venv", "bin", "python")
MOVE_WRIST = os.path.join(kit.BUILD, "cpp-client", "example", "move-wrist")

# Run by the virtual environment's python from a folder outside the tree (only the installed
# package can be imported): `SCRIPT blocking|both ADDRESS...`. blocking: the blocking client
# enables the wrist and moves it; both: then the asyncio client sends two chunks on its schedule
# and watches its status stream until the pose is reached. One process: in a loaded guest each
# start of python costs seconds. The replies' bound is 30 s: a forward (socat) is an ordinary
# process beside the real-time daemon and drives on the guest's one CPU, and waits behind them.
SCRIPT = """
import asyncio, sys, time, bytewrist, bytewrist.aio
mode, where = sys.argv[1], sys.argv[2:]
address = where[0] if len(where) == 1 else (where[0], int(where[1]))
assert "site-packages" in bytewrist.__file__, bytewrist.__file__

def near(rpy, goal):
    return rpy is not None and None not in rpy and max(abs(a - b) for a, b in zip(rpy, goal)) < 0.03

with bytewrist.connect(address, timeout=30) as wrist:
    wrist.enable()
    wrist.set(0.1, 0.05, 0.0)
    end = time.monotonic() + 60
    while not near(wrist.status()["rpy_meas"], (0.1, 0.05, 0.0)):
        assert time.monotonic() < end, "not reached: %s" % wrist.status()
        time.sleep(0.05)
    s = wrist.status()
    print("blocking reached", s["rpy_meas"], s["version"], bytewrist.__version__)

async def chunks():
    async with await bytewrist.aio.connect(address, timeout=30) as wrist:
        def policy(now):  # a chunk to 0.2 rad of pitch, sent twice on the schedule
            return now + 0.05, [(0.0, (0.0, 0.1, 0.0)), (0.4, (0.0, 0.2, 0.0))]
        sent = await bytewrist.aio.send_chunks(wrist, policy, every=0.3, duration=0.5)
        assert len(sent) == 2 and all(c.reply["points"] == 2 for c in sent), sent
        async with await wrist.subscribe(hz=20) as stream:
            end = time.monotonic() + 60
            async for s in stream:
                if near(s["rpy_meas"], (0.0, 0.2, 0.0)):
                    print("asyncio reached", s["rpy_meas"])
                    return
                assert time.monotonic() < end, "not reached: %s" % s

if mode == "both":
    asyncio.run(chunks())
"""


def run(argv, timeout=300):
    done = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, cwd="/")
    assert done.returncode == 0, "%s exited %d:\n%s%s" % (argv, done.returncode, done.stdout,
                                                         done.stderr)
    return done.stdout


def run_moving(w, argv):
    """run(argv), a program that enables and moves the wrist. When it failed because a stall of
    the whole guest latched loop_stalled (the daemon's own account, held to its status by the
    kit), the fault is cleared and the program runs again, as often as the kit allows a scenario;
    any other failure fails the test."""
    while True:
        try:
            return run(argv)
        except AssertionError as failed:
            s = w.client.status()
            if s["state"] != "fault" or kit.stall_behind_fault(w.config, s) is None:
                raise
            print("kit: %s failed after a host stall; running it again" % argv[0], failed)
            w.checked(s)  # clears the fault (at most Wrist.MAX_STALLS times), waits for ready


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def forward(workdir):
    """forward(socket) -> TCP port on 127.0.0.1 that reaches the daemon's Unix socket, as
    `ssh -L PORT:SOCKET robot` does on a workstation; forward.unix(port) -> a Unix socket path
    in front of that port, as `ssh -L LOCAL.sock:SOCKET robot` does."""
    started = []

    def start(argv, ready):
        # The hops ssh makes run on other machines; on the guest's one CPU, beside the real-time
        # daemon and drives, a normal-priority socat waited seconds for the CPU: real-time here,
        # below both.
        process = kit.Process(["chrt", "-f", "50"] + argv,
                              workdir.file("socat-%d.log" % len(started)))
        started.append(process)
        kit.wait_until(lambda: ready() or not process.running(), "socat to listen")
        assert process.running(), "socat exited: %s" % kit.tail(process.log)

    def tcp(path):
        port = free_port()
        start(["socat", "TCP-LISTEN:%d,bind=127.0.0.1,reuseaddr,fork" % port,
               "UNIX-CONNECT:" + path], lambda: listening(port))
        return port

    def unix(port):
        path = workdir.file("local.sock")
        start(["socat", "UNIX-LISTEN:%s,fork" % path, "TCP:127.0.0.1:%d" % port],
              lambda: os.path.exists(path))
        return path

    tcp.unix = unix
    yield tcp
    for process in started:
        process.kill()


def listening(port):
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


def test_the_pip_installed_package_moves_the_wrist_blocking_and_from_asyncio(config, wrist):
    w = wrist(config(), enable=False)
    out = run_moving(w, [VENV_PYTHON, "-c", SCRIPT, "both", w.config.socket]).splitlines()
    # The daemon's status names the version the package has.
    assert out[0].startswith("blocking reached ") and out[0].split()[-2] == out[0].split()[-1], out
    assert out[1].startswith("asyncio reached "), out
    # The last chunk ends at 0.2 rad of pitch and holds it.
    w.wait_status(lambda s: abs(s["rpy_meas"][1] - 0.2) < 0.03, "the wrist held at 0.2 rad")


def test_the_out_of_tree_cpp_example_built_against_the_package_moves_the_wrist(config, wrist):
    w = wrist(config(), enable=False)
    out = run_moving(w, [MOVE_WRIST, w.config.socket, "0", "-0.1", "0.05"])
    assert out.startswith("reached "), out
    assert kit.pose_error(json.loads(out.split(" ", 1)[1]), [0, -0.1, 0.05]) < 0.03
    # It disabled the wrist when done: the motion comes to rest, damps, and the drives stop.
    assert w.status()["state"] in ("disabling", "ready")
    w.wait_state("ready")


@pytest.mark.skipif(shutil.which("socat") is None, reason="socat (tools/setup installs it)")
def test_a_tcp_forward_of_the_socket_carries_the_python_client_and_bytewristctl(config, wrist,
                                                                                   forward):
    w = wrist(config(), enable=False)
    port = forward(w.config.socket)
    out = run_moving(w, [VENV_PYTHON, "-c", SCRIPT, "blocking", "127.0.0.1", str(port)])
    assert out.startswith("blocking reached "), out
    local = forward.unix(port)  # ssh -L LOCAL.sock:SOCKET: every client works unchanged
    status = json.loads(run([kit.CTL, "--socket", local, "status", "--json"]))
    assert status["state"] == "enabled" and status["version"], status
    run([kit.CTL, "--socket", local, "disable"])
    w.wait_state("ready")
