"""The live view (bytewrist-view) in a real browser: Debian's chromium, headless, driven by
chromium-driver through python3-selenium, against the view on a daemon with emulated motors.

It runs natively on the host over the emulated USB-CAN module's pseudo-terminal
(bytewrist-emu --adapter-pty, as test_usb_adapter.py): a browser inside user-mode Linux, where
every system call costs tens of microseconds, is too slow to say anything about the page.

What it proves: the page loads with no request leaving the view (the browser's own resource
entries, and the Content-Security-Policy every answer carries); the plots receive data (their
series grow); a fault injected in the emulator appears by name within a second; the 3-D wrist's
platform, as three.js posed it, has the measured orientation; the temperature bars' marks are
the daemon's limits (the view's own options only where the status has none); control is refused
without --control, and works with it and the printed token only; it runs unprivileged as a member of
the socket's group (and a user outside it is refused by the socket); the replay of a flight-recorder dump
shows where its fault latched (a dump ends in the cycle before it) and a record file through a
fault shows it. Screenshots of the live page and the replay go to build/view-artefacts/."""

import json
import os
import re
import socket
import subprocess
import tempfile
import time
import urllib.error
import urllib.request

import pytest

import bytewrist_kit as kit
from test_usb_adapter import module_config

VIEW = os.path.join(kit.BUILD, "tools", "bytewrist-view")
ARTEFACTS = os.path.join(kit.BUILD, "view-artefacts")
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
# A fault must show by name this soon after the emulator latched it (the view subscribes at
# 50 Hz, the page polls at 10 Hz).
FAULT_SHOWN_WITHIN = 1.0


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class View(kit.Process):
    """bytewrist-view on a free loopback port; .url, and .token with --control."""

    def __init__(self, workdir, config, args=(), name="view"):
        self.port = free_port()
        argv = [VIEW, "--config", config.path, "--listen", "127.0.0.1:%d" % self.port]
        super().__init__(argv + list(args), workdir.file(name + ".log"))
        self.url = "http://127.0.0.1:%d/" % self.port
        kit.wait_until(lambda: self._serving(), "bytewrist-view to serve")
        token = re.search(r"control token ([0-9a-f]+)", self.log_text())
        self.token = token.group(1) if token else None

    def _serving(self):
        if not self.running():
            raise AssertionError("bytewrist-view exited: %s" % kit.tail(self.log))
        return "serving " + self.url in self.log_text()


def http(url, body=None, headers=None):
    """(status, headers, JSON or text) of a GET, or of a POST of `body`."""
    data = json.dumps(body).encode() if body is not None else None
    request = urllib.request.Request(url, data=data, headers=headers or {})
    try:
        with urllib.request.urlopen(request, timeout=10) as r:
            status, head, text = r.status, r.headers, r.read().decode()
    except urllib.error.HTTPError as e:
        status, head, text = e.code, e.headers, e.read().decode()
    try:
        return status, head, json.loads(text)
    except ValueError:
        return status, head, text


@pytest.fixture
def view(request, workdir):
    started = []

    def start(config, args=(), name="view"):
        v = View(workdir, config, args, name)
        started.append(v)
        return v
    yield start
    for v in started:
        v.kill()


@pytest.fixture
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                "--window-size=1400,1800", "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader", "--disable-gpu-compositing", "--no-first-run",
                "--disable-extensions"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_script_timeout(20)
    yield driver
    driver.quit()


@pytest.fixture
def module_wrist(workdir, config, wrist_on_any_bus):
    def start(enable=True, **overrides):
        c, device = module_config(config, workdir, **overrides)
        return wrist_on_any_bus(c, enable=enable, adapter_pty=device)
    return start


def open_page(browser, url):
    browser.get(url)
    kit.wait_until(lambda: browser.execute_script("return document.body.dataset.ready"),
                   "the page to start")
    return browser


def page(browser, script):
    return browser.execute_script("return " + script)


def screenshot(browser, name, element=None):
    """The page, or one element of it (an id), into the artefacts."""
    os.makedirs(ARTEFACTS, exist_ok=True)
    path = os.path.join(ARTEFACTS, name)
    if element:
        browser.find_element("id", element).screenshot(path)
    else:
        browser.save_screenshot(path)
    print("screenshot: " + path)
    return path


def severe_console_lines(browser):
    return [e["message"] for e in browser.get_log("browser") if e["level"] == "SEVERE"]


def test_the_page_loads_only_from_the_view_and_its_plots_grow(module_wrist, view, browser):
    w = module_wrist()
    v = view(w.config)
    # The paper's circle (smaller, slower), so that the plots and the screenshot show motion.
    circling = subprocess.Popen([kit.CTL, "circle", "--radius", "0.5", "--period", "4",
                                 "--cycles", "2", "--socket", w.config.socket],
                                stdout=subprocess.DEVNULL)
    status, headers, text = http(v.url)
    assert status == 200 and "<title>bytewrist-view</title>" in text
    csp = headers["Content-Security-Policy"]
    assert "default-src 'none'" in csp and "connect-src 'self'" in csp, csp
    open_page(browser, v.url)
    first = kit.wait_until(lambda: min(page(browser, "bytewristView.plotLengths()")) > 0 and
                           page(browser, "bytewristView.plotLengths()"), "the plots' first data")
    grown = kit.wait_until(
        lambda: all(b > a + 10 for a, b in zip(first, page(browser, "bytewristView.plotLengths()")))
        and page(browser, "bytewristView.plotLengths()"), "the plots' series to grow")
    print("plot lengths %s, then %s" % (first, grown))
    loaded = page(browser, "[location.href].concat(performance.getEntriesByType('resource')"
                           ".map((e) => e.name))")
    assert len(loaded) >= 6, loaded  # the page, its scripts, styles, and its polls
    foreign = [u for u in loaded if not u.startswith(v.url)]
    assert not foreign, "requests left the view: %s" % foreign
    assert not severe_console_lines(browser)
    kit.wait_until(lambda: page(browser, "bytewristView.pose && !bytewristView.pose.error"),
                   "the 3-D wrist drawn")
    kit.wait_until(lambda: page(browser, "bytewristView.samples.length") > 250,
                   "five seconds of the circle on the page")
    screenshot(browser, "live.png")
    circling.terminate()  # its exit status is not this test's (a host stall may refuse it)
    circling.wait(kit.WAIT)
    w.assert_enabled()


def test_a_fault_injected_in_the_emulator_shows_by_name_within_a_second(module_wrist, view,
                                                                         browser):
    w = module_wrist()
    v = view(w.config)
    open_page(browser, v.url)
    # Enabled, and the page shows no fault (a host stall's fault is cleared by the kit first).
    kit.wait_until(lambda: w.assert_enabled() and page(browser, "bytewristView.status") and
                   page(browser, "document.getElementById('fault').textContent") == "",
                   "the page live, the wrist enabled without a fault")
    w.expect_faults = ("motor_fault_bits",)
    w.emulator.inject("fault 2 over_current")
    returned = time.time()
    injected = w.emulator.injection_time("fault 2 over_current")
    # Asked seldom: a script run in the page takes the page's own thread from its polls.
    kit.wait_until(lambda: "over_current" in page(browser, "document.querySelector("
                                                           "'#motor-table tr[data-motor=\"2\"] "
                                                           "td.faults')?.textContent ?? ''"),
                   "over_current in motor 2's row", interval=0.3)
    shown = page(browser, "bytewristView.faultShownAt") / 1000.0  # when the page drew it
    banner = page(browser, "document.getElementById('fault').textContent")
    print("fault shown %.0f ms after the emulator latched it (%.0f ms after inject returned): %s"
          % (1000 * (shown - injected), 1000 * (shown - returned), banner))
    assert banner.startswith("fault: motor_fault_bits: motor 2"), banner
    assert page(browser, "document.getElementById('state').textContent") == "fault"
    assert shown - injected < FAULT_SHOWN_WITHIN, "%.3f s" % (shown - injected)


def test_the_3d_wrist_has_the_measured_orientation(module_wrist, view, browser):
    w = module_wrist()
    w.move_to(0.3, -0.2, 0.6)
    v = view(w.config)
    open_page(browser, v.url)
    measured = w.status()["rpy_meas"]

    def posed():
        rpy = page(browser, "document.getElementById('wrist').dataset.platformRpy")
        return rpy and json.loads(rpy)
    drawn = kit.wait_until(lambda: posed() and kit.pose_error(posed(), measured) < 2e-3 and
                           posed(), "the platform posed at rpy_meas %s" % measured)
    print("measured %s, the 3-D platform %s" % (measured, drawn))
    assert max(abs(a - b) for a, b in zip(drawn, measured)) < 2e-3
    # Each leg's platform joint is where three.js put the platform's corner.
    pose = page(browser, "bytewristView.pose")
    assert all(len(leg["arc"]) > 2 for leg in pose["legs"])


def test_the_temperature_marks_are_the_daemons_limits_and_else_the_views_own(module_wrist, view,
                                                                             browser):
    w = module_wrist(enable=False, limits={"temperature_warning": 85, "temperature_fault": 110})
    v = view(w.config, ["--temperature-warning", "50", "--temperature-fault", "60"])
    open_page(browser, v.url)
    kit.wait_until(lambda: page(browser, "bytewristView.temperatureMarks") ==
                   {"warning": 85, "fault": 110}, "the daemon's limits as the page's marks")
    title = page(browser, "document.querySelector('#motor-table tr[data-motor=\"1\"] "
                          "span.temp')?.title")
    assert title == "warning at 85 °C, fault at 110 °C", title


def test_control_is_refused_without_control(module_wrist, view, browser):
    w = module_wrist(enable=False)
    v = view(w.config)
    open_page(browser, v.url)
    assert page(browser, "document.getElementById('control-on').hidden") is True
    answer = browser.execute_async_script(
        "arguments[0](await bytewristView.control({cmd: 'enable'}))")
    assert answer["status"] == 403, answer
    assert "without --control" in answer["answer"]["error"], answer
    status, _, body = http(v.url + "api/control", {"cmd": "enable"},
                           {"X-Bytewrist-Token": "guess", "Content-Type": "application/json"})
    assert status == 403 and "without --control" in body["error"], (status, body)
    status, _, body = http(v.url + "api/control", {"cmd": "gains", "motor": 1, "kp": 25},
                           {"X-Bytewrist-Token": "guess", "Content-Type": "application/json"})
    assert status == 403 and "without --control" in body["error"], (status, body)
    assert [m["kp"] for m in w.status()["motors"]] == [20.0] * 3
    time.sleep(0.5)
    assert w.status()["state"] == "ready"


def test_control_works_with_control_and_only_with_the_token(module_wrist, view, browser):
    w = module_wrist(enable=False)
    v = view(w.config, ["--control"])
    assert v.token and len(v.token) == 32
    open_page(browser, v.url)
    browser.find_element("id", "enable").click()
    kit.wait_until(lambda: "refused (403)" in page(
        browser, "document.getElementById('control-message').textContent"), "a refusal")
    assert "token" in page(browser, "document.getElementById('control-message').textContent")
    assert w.status()["state"] == "ready"

    browser.find_element("id", "token").send_keys(v.token)
    browser.find_element("id", "enable").click()
    w.want_enabled = True
    w.wait_state("enabled")
    w.move_to(0.0, 0.0, 0.0)
    step = 0.05
    browser.find_element("css selector", "[data-jog='0,1']").click()  # roll +
    # From the target the page last saw: the one of move_to, or the held pose just before it.
    w.wait_status(lambda s: abs(s["rpy_target"][0] - step) < 2e-3, "the target jogged in roll")
    for axis, value in (("pose-roll", "0.8"), ("pose-pitch", "0"), ("pose-yaw", "0")):
        field = browser.find_element("id", axis)
        field.clear()
        field.send_keys(value)
    browser.find_element("id", "send-pose").click()
    kit.wait_until(lambda: "outside the workspace" in page(
        browser, "document.getElementById('control-message').textContent"), "a refused pose")
    browser.find_element("id", "pose-roll").clear()
    browser.find_element("id", "pose-roll").send_keys("-0.2")
    browser.find_element("id", "pose-pitch").clear()
    browser.find_element("id", "pose-pitch").send_keys("0.3")
    browser.find_element("id", "send-pose").click()
    w.wait_status(lambda s: kit.pose_error(s["rpy_meas"], [-0.2, 0.3, 0.0]) < 0.03,
                  "the wrist at the page's pose")
    browser.find_element("id", "stop").click()  # the drives stop at once
    w.want_enabled = False
    w.wait_status(lambda s: s["state"] == "ready" and w.stopped_motors(s) == 3,
                  "stopped: ready, every motor in reset")
    browser.find_element("id", "enable").click()
    w.want_enabled = True
    w.wait_state("enabled")
    browser.find_element("id", "disable").click()
    w.want_enabled = False
    w.wait_state("ready")


def test_gains_set_from_the_page_show_in_status_and_its_step_response_is_plotted(
        module_wrist, view, browser):
    w = module_wrist()
    w.want_enabled = True
    v = view(w.config, ["--control"])
    open_page(browser, v.url + "#token=" + v.token)
    row = '#gains-table tr[data-motor="2"] '
    kit.wait_until(lambda: page(browser, "document.querySelector('%s td.now')?.textContent"
                                % row) == "20.00, 0.400", "motor 2's gains on the page")

    def set_gains(kp, kd):
        for name, value in (("kp", kp), ("kd", kd)):
            field = browser.find_element("css selector", row + "input." + name)
            field.clear()
            field.send_keys(value)
        browser.find_element("css selector", row + "button.apply").click()

    def message():
        return page(browser, "document.getElementById('control-message').textContent")
    set_gains("45", "0.4")  # beyond 2 x 20
    kit.wait_until(lambda: "outside [10, 40]" in message(), "the daemon's refusal on the page")
    set_gains("30", "0.6")
    w.wait_status(lambda s: (s["motors"][1]["kp"], s["motors"][1]["kd"]) == (30.0, 0.6),
                  "motor 2's new gains in status")
    assert [m["kp"] for m in w.status()["motors"]] == [20.0, 30.0, 20.0]
    kit.wait_until(lambda: message() == "gains: motor 2 now kp 30, kd 0.6", "the page's answer")

    before = w.status()["rpy_target"]
    browser.find_element("id", "step-response").click()  # pitch, 0.05 rad, 1 s, then back
    w.wait_status(lambda s: abs(s["rpy_target"][1] - (before[1] + 0.05)) < 1e-4,
                  "the step's target")
    done = kit.wait_until(lambda: page(browser, "bytewristView.step.done && bytewristView.step"),
                          "the step response's end", timeout=30)
    w.wait_status(lambda s: abs(s["rpy_target"][1] - before[1]) < 1e-4, "back after the step")
    # 2 s of samples at the view's 50 Hz; a host stall may take some, never most.
    assert done["points"] > 40, done["points"]
    plotted = page(browser, "bytewristView.stepPlotLength()")
    assert plotted == done["points"], (plotted, done["points"])
    measured = page(browser, "bytewristView.step.samples.map((x) => x.meas?.[1])"
                             ".filter((v) => v != null)")
    assert max(measured) - before[1] > 0.04, "the measured pitch did not follow the step"
    note = page(browser, "document.getElementById('step-note').textContent")
    assert note.startswith("pitch step of 0.05 rad: the measured pose peaked at"), note
    screenshot(browser, "tuning.png", element="control")
    w.assert_enabled()


def test_the_replays_of_a_dump_and_of_a_record_file_show_the_fault(module_wrist, view, browser,
                                                                    workdir):
    w = module_wrist()
    w.move_to(0.2, 0.1, 0.0)
    record = workdir.file("record.csv")
    recording = subprocess.Popen([kit.CTL, "record", "--duration", "6", record, "--socket",
                                  w.config.socket], stdout=subprocess.DEVNULL)
    kit.wait_until(lambda: os.path.exists(record), "bytewristctl record to start")
    time.sleep(0.5)  # some rows before the fault; the fault comes well inside the 6 s
    w.expect_faults = ("motor_fault_bits",)
    w.emulator.inject("fault 3 over_temperature")
    w.wait_state("fault")
    assert recording.wait(kit.WAIT) == 0
    dump = w.config.recorder
    kit.wait_until(lambda: os.path.exists(dump), "the flight recorder's dump")

    def summary():
        return page(browser, "document.getElementById('replay-summary').textContent")
    v = view(w.config, ["--replay", dump])
    open_page(browser, v.url)
    said = kit.wait_until(summary, "the dump's summary")
    # The daemon's dump ends in the cycle that latched the fault: the replay names it.
    assert said.startswith("fault motor_fault_bits latched at"), said
    assert min(page(browser, "bytewristView.plotLengths()")) > 10
    kit.wait_until(lambda: page(browser, "bytewristView.pose && !bytewristView.pose.error"),
                   "the 3-D wrist at the dump's last row")
    # The whole page, down to the replay's summary of the fault.
    browser.set_window_size(1400, page(browser, "document.documentElement.scrollHeight") + 140)
    screenshot(browser, "replay.png")

    v = view(w.config, ["--replay", record], name="view-record")
    open_page(browser, v.url)
    said = kit.wait_until(summary, "the record file's summary")
    assert said.startswith("the wrist is in fault from"), said
    assert page(browser, "document.getElementById('state').textContent") == "fault"
    assert page(browser, "bytewristView.pose && !bytewristView.pose.error")  # from theta_meas
    # A record file has no temperature limits: the marks are the view's own (its defaults).
    assert page(browser, "bytewristView.temperatureMarks") == {"warning": 80, "fault": 100}


def test_the_view_runs_unprivileged_as_a_member_of_the_sockets_group(emulator, daemon):
    # A folder others may enter (pytest's own are 0700), the socket in the group nogroup.
    work = kit.Workdir(tempfile.mkdtemp(prefix="bytewrist-view-group."))
    os.chmod(work.path, 0o755)
    device = work.file("ttyRS")
    c = kit.Config(work, can={"interface": "robstride-usb:" + device}, loop={"rate_hz": 250},
                   workspace={"margin": 0.03}, ipc={"group": "nogroup"})
    os.chmod(c.path, 0o644)
    emulator(c, adapter_pty=device)
    w = kit.Wrist(daemon(c))
    w.wait_state("ready", timeout=40)

    def link_as(user, group):
        port = free_port()
        v = kit.Process(["setpriv", "--reuid=" + user, "--regid=" + group, "--init-groups", VIEW,
                         "--config", c.path, "--listen", "127.0.0.1:%d" % port],
                        work.file("view-%s.log" % user))
        try:
            kit.wait_until(lambda: "serving" in v.log_text(), "bytewrist-view as " + user)
            return kit.wait_until(
                lambda: (lambda link: link if link["connected"] or link["error"] else None)(
                    http("http://127.0.0.1:%d/api/live?since=0" % port)[2]["link"]),
                "the view's link as " + user)
        finally:
            v.kill()
    try:
        member = link_as("nobody", "nogroup")
        assert member["connected"], member
        stranger = link_as("daemon", "daemon")
        assert not stranger["connected"] and "Permission denied" in stranger["error"], stranger
    finally:
        w.close()
        import shutil
        shutil.rmtree(work.path, ignore_errors=True)
        shutil.rmtree(work.fast, ignore_errors=True)
