"""What the live view costs the daemon and the browser, in one run (docs/PERFORMANCE.md).

  /usr/bin/python3 bench/view_load.py [SECONDS]     (BUILD=build, natively: no vcan needed)

The emulated drives behind the emulated USB-CAN module's pseudo-terminal and bytewristd at 250 Hz
(the system kit, as tests/system/test_view.py), the circle streamed throughout
(`bytewristctl circle --radius 0.5 --period 2`); then three phases of SECONDS each (default 30):
no view, bytewrist-view with headless chromium on its page, no view again. For each phase: the
loop's overruns, skipped deadlines and period p99 (the daemon's status), and in the middle one
the CPU share of bytewrist-view and of the browser's whole process tree (/proc utime + stime).
It reports; it never fails on a number."""

import os
import socket
import subprocess
import sys
import tempfile
import time

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(TOP, "tests", "system"))
import bytewrist_kit as kit  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def tree_seconds(root):
    """CPU seconds (user + system) of a process and all its descendants."""
    children = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open("/proc/%s/stat" % name) as f:
                    fields = f.read().rsplit(")", 1)[1].split()
                children.setdefault(int(fields[1]), []).append(int(name))
            except OSError:
                pass
    total, pending = 0.0, [root]
    while pending:
        pid = pending.pop()
        pending += children.get(pid, [])
        try:
            with open("/proc/%d/stat" % pid) as f:
                fields = f.read().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / TICK
        except OSError:
            pass
    return total


def loop_of(client):
    return client.status()["loop"]


def phase(client, seconds, name, measure=()):
    start = loop_of(client)
    cpu0 = [tree_seconds(pid) for _, pid in measure]
    t0 = time.monotonic()
    time.sleep(seconds)
    elapsed = time.monotonic() - t0
    end = loop_of(client)
    shares = ["%s %.1f %% of a core" % (what, 100 * (tree_seconds(pid) - c) / elapsed)
              for (what, pid), c in zip(measure, cpu0)]
    print("| %s | %d | %d | %d | %.0f | %s |" % (
        name, end["cycles"] - start["cycles"], end["overruns"] - start["overruns"],
        end["skipped_deadlines"] - start["skipped_deadlines"], end["period_p99_us"],
        ", ".join(shares) or "—"), flush=True)


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 30.0
    work = kit.Workdir(tempfile.mkdtemp(prefix="bytewrist-view-load."))
    device = work.file("ttyRS")
    config = kit.Config(work, can={"interface": "robstride-usb:" + device},
                        loop={"rate_hz": 250}, workspace={"margin": 0.03})
    emulator = kit.Emulator(work, config, adapter_pty=device)
    daemon = kit.Daemon(work, config)
    started = [emulator, daemon]
    try:
        client = daemon.client()
        kit.wait_until(lambda: client.status()["state"] == "ready", "the daemon ready")
        client.enable()
        kit.wait_until(lambda: client.status()["state"] == "enabled", "enabled")
        cycles = int(3 * seconds / 2) + 4
        started.append(kit.Process([kit.CTL, "circle", "--radius", "0.5", "--period", "2",
                                    "--cycles", str(cycles), "--socket", config.socket],
                                   work.file("circle.log")))
        time.sleep(2)
        print("| phase (%.0f s each) | cycles | overruns | skipped deadlines | period p99 (µs) "
              "| CPU |" % seconds)
        print("|---|---|---|---|---|---|")
        phase(client, seconds, "no view")
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        view = kit.Process([os.path.join(kit.BUILD, "tools", "bytewrist-view"), "--config",
                            config.path, "--listen", "127.0.0.1:%d" % port], work.file("view.log"))
        started.append(view)
        kit.wait_until(lambda: "serving" in view.log_text(), "bytewrist-view")
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
        options = webdriver.ChromeOptions()
        options.binary_location = "/usr/bin/chromium"
        for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                    "--window-size=1400,1800", "--use-angle=swiftshader",
                    "--enable-unsafe-swiftshader", "--disable-gpu-compositing"):
            options.add_argument(arg)
        service = Service("/usr/bin/chromedriver")
        browser = webdriver.Chrome(service=service, options=options)
        try:
            browser.get("http://127.0.0.1:%d/" % port)
            kit.wait_until(lambda: browser.execute_script("return document.body.dataset.ready"),
                           "the page")
            time.sleep(2)
            polls = browser.execute_script("return bytewristView.polls")
            phase(client, seconds, "bytewrist-view and chromium on its page",
                  [("bytewrist-view", view.pid), ("chromium", service.process.pid)])
            polls = browser.execute_script("return bytewristView.polls") - polls
            print("the page polled %.1f times a second" % (polls / seconds), file=sys.stderr)
        finally:
            browser.quit()
        view.stop()
        started.remove(view)
        phase(client, seconds, "no view again")
    finally:
        for process in reversed(started):
            process.kill()


if __name__ == "__main__":
    main()
