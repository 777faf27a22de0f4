"""The socket under load (docs/protocol.md, "Framing"): subscribers that never read stay
subscribed, are sent no backlog, and do not stop a polite client getting its answers."""

import array
import fcntl
import json
import select
import socket
import termios
import time

SLEEPERS = 10
SLEEPER_HZ = 500
# Daemon seconds (status "t") the sleepers sleep through: at 500 Hz each is due ~5000 statuses of
# ~1.5 kB, many times what its socket and the daemon's 1 MiB per-client buffer hold.
SLEEP_S = 10.0
ANSWER_TIMEOUT_S = 10.0  # a polite request unanswered this long is a daemon held up, not a stall


def connected(path):
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    sock.connect(path)
    return sock


def hung_up(sock):
    """The daemon closed this connection (seen without reading from it)."""
    poller = select.poll()
    poller.register(sock, select.POLLRDHUP)
    return any(events & (select.POLLRDHUP | select.POLLHUP | select.POLLERR)
               for _, events in poller.poll(0))


def lines_waiting(sock):
    """Whole lines the kernel holds for this socket, unread."""
    queued = array.array("i", [0])
    fcntl.ioctl(sock, termios.FIONREAD, queued)
    return sock.recv(queued[0], socket.MSG_PEEK).count(b"\n") if queued[0] else 0


class Polite:
    """A client that asks for status and waits for the answer, one request at a time."""

    def __init__(self, path):
        self.sock = connected(path)
        self.sock.settimeout(ANSWER_TIMEOUT_S)
        self.reader = self.sock.makefile("rb")

    def status(self):
        self.sock.sendall(b'{"cmd":"status"}\n')
        line = self.reader.readline()
        assert line, "the daemon closed the polite client's connection"
        return json.loads(line)


def test_subscribers_that_never_read_stay_subscribed_and_a_polite_client_gets_its_answers(
        config, wrist):
    c = config()
    wrist(c)
    sleepers = [connected(c.socket) for _ in range(SLEEPERS)]
    for s in sleepers:
        s.sendall(b'{"cmd":"subscribe","hz":%d}\n' % SLEEPER_HZ)
    polite = Polite(c.socket)
    start = polite.status()["t"]
    answers = 0
    while True:
        s = polite.status()  # each within ANSWER_TIMEOUT_S, or the socket's timeout fails it
        answers += 1
        if s["t"] - start >= SLEEP_S:
            break
        time.sleep(0.02)
    print("%d polite answers over %.1f s of the daemon's time" % (answers, s["t"] - start))
    dropped = [i for i, s in enumerate(sleepers) if hung_up(s)]
    assert not dropped, "the daemon hung up on sleeping subscribers %s" % dropped

    # One wakes up: after what its socket held, the newest status, not a backlog of old ones.
    sleeper = sleepers[0]
    resumed = polite.status()["t"]
    held = lines_waiting(sleeper)  # the acknowledgement, then statuses; one more may be cut short
    reader = sleeper.makefile("rb")
    sleeper.settimeout(ANSWER_TIMEOUT_S)
    assert json.loads(reader.readline())["subscribed"] is True
    older = 0
    while json.loads(reader.readline())["t"] < resumed:
        older += 1
        # The statuses its socket held (held - 1) and the one the full socket cut short.
        assert older <= held, "more old statuses than its socket held (%d): a backlog" % held
    print("the woken subscriber read %d older statuses (its socket held %d lines), then a "
          "newer one" % (older, held))
    for s in sleepers:
        s.close()
