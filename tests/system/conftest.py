"""Fixtures of the system suite (tests/system/bytewrist_kit.py does the work). Each scenario gets its
own workdir; everything it starts is stopped by PID when it ends; when it fails, the report shows
the daemon's and the emulator's logs and the tail of the bus capture."""

import os

import pytest

import bytewrist_kit as kit

_ARTIFACTS = pytest.StashKey()


def _logs_of(item):
    return item.stash.setdefault(_ARTIFACTS, [])


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.failed:
        for title, path in _logs_of(item):
            report.sections.append((title, kit.tail(path, 40)))


def _register(request, title, path):
    _logs_of(request.node).append((title, path))


@pytest.fixture
def workdir(tmp_path):
    work = kit.Workdir(str(tmp_path))
    yield work
    import shutil
    shutil.rmtree(work.fast, ignore_errors=True)


@pytest.fixture
def config(workdir):
    """config(**overrides): the shipped config with this test's paths and nested overrides, as a
    file."""
    made = {}

    def make(name="wrist.yaml", **overrides):
        made[name] = kit.Config(workdir, name=name, **overrides)
        return made[name]
    return make


def _processes(request, workdir, program, what, default_name):
    """A starter of program (kit.Emulator, kit.Daemon) whose logs a failure prints and whose
    processes the scenario's end kills."""
    started = []

    def start(config, name=default_name, **options):
        process = program(workdir, config, name=name, **options)
        started.append(process)
        _register(request, "%s log (%s)" % (what, name), process.log)
        return process
    yield start
    for process in started:
        process.kill()


@pytest.fixture
def emulator(request, workdir):
    """emulator(config, inject=[...], args=[...]): bytewrist-emu with run-time injection."""
    yield from _processes(request, workdir, kit.Emulator, "emulator", "emu")


@pytest.fixture
def daemon(request, workdir):
    """daemon(config, args=[...]): bytewristd, not waited for (daemon(...).client() waits for its
    socket)."""
    yield from _processes(request, workdir, kit.Daemon, "daemon", "daemon")


@pytest.fixture
def bus(request, workdir):
    """The bus capture of this scenario, started before anything else talks on the bus."""
    capture = kit.Bus(workdir)
    _register(request, "bus capture (tail)", capture.path)
    yield capture
    capture.stop()


@pytest.fixture
def wrist_on_any_bus(emulator, daemon):
    """wrist_on_any_bus(config, inject=..., emu_args=..., enable=True, **emulator_options): as
    wrist, with no capture of the bus (the emulated USB-CAN module's pseudo-terminal has none);
    emulator_options go to the emulator (e.g. adapter_pty=PATH)."""
    made = []

    def start(config, inject=(), emu_args=(), enable=True, **emulator_options):
        emu = emulator(config, inject=inject, args=emu_args, **emulator_options)
        d = daemon(config)
        w = kit.Wrist(d)
        made.append(w)
        w.emulator, w.config = emu, config
        w.wait_state("ready", timeout=40)
        if enable:
            w.enable()
        return w
    yield start
    for w in made:
        w.close()


@pytest.fixture
def wrist(bus, wrist_on_any_bus):
    """wrist(config, inject=..., emu_args=..., enable=True): emulator, daemon ready (and enabled),
    the bus captured from before they start; returns a kit.Wrist (its .client is the shipped
    Python client) with .emulator and .daemon."""
    return wrist_on_any_bus


def pytest_report_header(config):
    return "bytewrist system kit: BUILD=%s, interface %s, %s CPU(s)" % (
        kit.BUILD, kit.IFACE, os.cpu_count())


@pytest.fixture(scope="module")
def systemd_guest(tmp_path_factory):
    """A booted Debian with systemd as PID 1 and this build's .deb installed (service_guest.py),
    for a whole module. $BYTEWRIST_SERVICE_DROPIN names a unit drop-in to install for
    bytewrist@.service first: a deliberately broken unit, to see the service tests fail."""
    import service_guest
    work = str(tmp_path_factory.mktemp("service"))
    deb = service_guest.build_deb(work)
    dropins = []
    if os.environ.get("BYTEWRIST_SERVICE_DROPIN"):
        with open(os.environ["BYTEWRIST_SERVICE_DROPIN"]) as f:
            dropins.append(f.read())
    guest = service_guest.Guest(work, deb, dropins)
    yield guest
    guest.shutdown()  # the root stays in the basetemp, its journal in var/log/journal
