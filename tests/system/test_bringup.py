"""Bringing drives up with bytewristctl's bus verbs, against emulated drives on a vcan bus (this
module) and behind the emulated USB-CAN module on a pseudo-terminal (test_bringup_usb.py runs the
same scenarios there): three drives fresh at ID 127 given IDs 1-3 one at a time, zeroed, saved,
power-cycled and the emulator restarted (its state file is their flash); positions read with
nothing enabled; home-offsets pasted into a config that then starts; a zero refused by a drive in
position mode; parameters by name and index; every bus verb refused while a daemon runs; the
version reply never taken as feedback."""

import json
import re

import pytest
import yaml

import bytewrist_kit as kit


@pytest.fixture
def on_bus(workdir, config):
    """on_bus(**overrides) -> (config, iface, emulator options): a config on this module's bus."""
    def make(**overrides):
        c = config(**overrides)
        return c, kit.IFACE, {}
    return make


def verb(iface, c, *args):
    return kit.ctl(*args, "--iface", iface, "--config", c.path)


def json_lines(result):
    return [json.loads(line) for line in result.stdout.splitlines() if line.strip()]


def scan(iface, c):
    result = verb(iface, c, "scan", "--json")
    return sorted((m["id"], m["uid"]) for m in json_lines(result))


def positions(iface, c, *ids):
    args = [a for i in ids for a in ("--id", i)]
    result = verb(iface, c, "positions", "--json", *args)
    return {m["id"]: m for m in json_lines(result) if "id" in m}, result


def test_three_drives_at_127_get_ids_zeros_and_keep_only_what_was_saved(on_bus, workdir,
                                                                       emulator):
    # Drives whose saved zero survives a power cycle (without, the emulator's moves).
    c, iface, bus = on_bus()
    c, iface, bus = on_bus(motors=[dict(m, zero_stored=True) for m in c.data["motors"]])
    state = workdir.file("flash.json")
    emu_args = ["--start-id", "127", "--state", state]
    emu = emulator(c, args=emu_args, inject=["blackout-after-zero on"], **bus)
    found = scan(iface, c)
    assert [i for i, _ in found] == [127, 127, 127], found

    refused = verb(iface, c, "set-id", "--id", 127, "--new-id", 1)
    assert refused.returncode == 1, refused
    assert "3 motors answer at ID 127" in refused.stderr, refused.stderr

    # One drive at a time on the bus: the others unplugged.
    emu.inject("silent #2 on")
    emu.inject("silent #3 on")
    done = verb(iface, c, "set-id", "--id", 127, "--new-id", 1)
    assert done.returncode == 0, done.stderr
    assert re.match(r"motor 127 \(uid \w+\) is now motor 1;", done.stdout), done.stdout
    emu.inject("position #1 0.4")
    zeroed = verb(iface, c, "zero", "--id", 1, "--yes", "--save")
    assert zeroed.returncode == 0, zeroed.stderr
    assert "zero set (reads " in zeroed.stdout and "saved to flash" in zeroed.stdout, zeroed.stdout

    emu.inject("silent #2 off")
    assert verb(iface, c, "set-id", "--id", 127, "--new-id", 2).returncode == 0
    assert verb(iface, c, "save", "--id", 2).returncode == 0      # the ID, before the zero
    emu.inject("position #2 -0.3")
    assert verb(iface, c, "zero", "--id", 2, "--yes").returncode == 0   # not saved

    emu.inject("silent #3 off")
    assert verb(iface, c, "set-id", "--id", 127, "--new-id", 3).returncode == 0  # not saved
    assert [i for i, _ in scan(iface, c)] == [1, 2, 3]
    read, result = positions(iface, c)
    assert result.returncode == 0, result.stderr
    for i in (1, 2):
        assert abs(read[i]["position"]) < 0.01, read[i]
        assert read[i]["mode"] == "reset", read[i]

    emu.inject("power_cycle all")
    assert [i for i, _ in scan(iface, c)] == [1, 2, 127], "only saved IDs kept"
    read, _ = positions(iface, c, 1, 2)
    assert abs(read[1]["position"]) < 0.01, ("the saved zero is kept", read[1])
    assert abs(read[2]["position"] + 0.3) < 0.01, ("the unsaved zero is lost", read[2])

    assert emu.stop() == 0
    emulator(c, args=emu_args, name="emu-again", **bus)
    assert [i for i, _ in scan(iface, c)] == [1, 2, 127], "the flash kept across a restart"
    read, _ = positions(iface, c, 1, 2)
    assert abs(read[1]["position"]) < 0.01, read[1]
    assert abs(read[2]["position"] + 0.3) < 0.01, read[2]


def test_a_zero_sent_to_a_drive_in_position_mode_is_reported_not_taken(on_bus, emulator):
    c, iface, bus = on_bus()
    emulator(c, inject=["position 2 0.3"], **bus)
    mode = verb(iface, c, "param", "set", "--id", 2, "run_mode", 1)
    assert mode.returncode == 0, mode.stderr
    result = verb(iface, c, "zero", "--id", 2, "--yes", "--json")
    assert result.returncode == 1, result
    reply = json_lines(result)[0]
    assert reply["zeroed"] is False and reply["saved"] is False, reply
    assert abs(reply["position"] - 0.3) < 0.01, reply
    text = verb(iface, c, "zero", "--id", 2, "--yes")
    assert "zero NOT taken" in text.stdout and "position (PP) mode" in text.stdout, text.stdout


def test_parameters_by_name_and_index_and_refusals(on_bus, emulator):
    c, iface, bus = on_bus()
    emulator(c, inject=["position 1 0.25"], **bus)
    got = json_lines(verb(iface, c, "param", "get", "--id", 1, "loc_kp", "--json"))[0]
    assert got == {"id": 1, "index": "0x701E", "param": "loc_kp", "value": 40}, got
    written = verb(iface, c, "param", "set", "--id", 1, "0x7028", 20000)
    assert written.returncode == 0, written.stderr
    assert "canTimeout (0x7028) = 20000 (in RAM; `save --id 1` stores it)" in written.stdout
    # The host-tool indices the maker's SDK reads.
    host = json_lines(verb(iface, c, "param", "get", "--id", 1, "0x3016", "--json"))[0]
    assert abs(host["value"] - 0.25) < 0.01, host
    for name in ("mechPos", "0x3016"):
        refused = verb(iface, c, "param", "set", "--id", 1, name, 1)
        assert refused.returncode == 1 and "read-only" in refused.stderr, refused
    unknown = verb(iface, c, "param", "set", "--id", 1, "0x7000", 1)
    assert unknown.returncode == 1 and "unknown parameter" in unknown.stderr, unknown
    version = json_lines(verb(iface, c, "version", "--id", 1, "--json"))[0]
    assert version == {"id": 1, "firmware": "0.5.1.0"}, version


def test_home_offsets_pasted_into_the_config_make_the_present_pose_home(on_bus, workdir,
                                                                        emulator, daemon):
    c, iface, bus = on_bus()
    emulator(c, inject=["position 1 1.2", "position 2 -0.9", "position 3 0.5"], **bus)
    before, _ = positions(iface, c)
    result = verb(iface, c, "home-offsets")
    assert result.returncode == 0, result.stderr
    pasted = yaml.safe_load(result.stdout)
    assert [m["zero_offset"] for m in pasted["motors"]] == pytest.approx(
        [before[i]["position"] for i in (1, 2, 3)], abs=1e-5)
    home = kit.Config(workdir, name="home.yaml", **kit.merged(c.data, pasted))
    pose = verb(iface, home, "positions", "--json")
    assert json_lines(pose)[-1]["rpy"] == pytest.approx([0, 0, 0], abs=0.01), pose.stdout
    w = kit.Wrist(daemon(home))
    w.wait_state("ready", timeout=40)
    assert w.status()["rpy_meas"] == pytest.approx([0, 0, 0], abs=0.01)


BUS_VERBS = [("scan",), ("positions",), ("version", "--id", 1),
             ("param", "get", "--id", 1, "run_mode"), ("param", "set", "--id", 1, "run_mode", 0),
             ("save", "--id", 1), ("zero", "--id", 1, "--yes"),
             ("set-id", "--id", 1, "--new-id", 9), ("home-offsets",)]


def test_every_bus_verb_is_refused_while_the_daemon_holds_the_interface(on_bus, emulator,
                                                                        daemon):
    c, iface, bus = on_bus()
    emulator(c, **bus)
    d = daemon(c)
    w = kit.Wrist(d)
    w.wait_state("ready", timeout=40)
    for args in BUS_VERBS + [("commission", "--yes")]:
        result = verb(iface, c, *args)
        assert result.returncode == 5, (args, result)
        assert ("bytewristd (pid %d, socket %s) drives the motors on %s" % (
            d.pid, c.socket, iface)) in result.stderr, (args, result.stderr)
        assert "--force" in result.stderr
    assert w.status()["fault"] is None
    w.close()
    assert d.stop() == 0
    assert verb(iface, c, "positions").returncode == 0, "the lock goes with the daemon"


def test_a_version_reply_is_never_taken_as_feedback_by_a_daemon_or_the_decoder(config, bus,
                                                                               wrist):
    """The version query sent as another host (0xFC) while the daemon (0xFD) runs: the reply is a
    type-2 frame whose payload starts 00 C4 56; read as a status it would say ~1050 °C."""
    c = config()
    w = wrist(c, enable=False)
    mark = bus.mark()
    result = kit.ctl("version", "--id", 2, "--host", "0xFC", "--force", "--iface", kit.IFACE,
                     "--config", c.path)
    assert result.returncode == 0 and result.stdout == "motor 2: firmware 0.5.1.0\n", result
    # Only the frames to host 0xFC are decoded (the whole capture is slow to decode).
    to_other_host = [l for l in bus.caught_up().lines()[mark:] if re.search(r" 0[0-9A-F]{5}FC#", l)]
    replies = [f for f in kit.decode(to_other_host) if f and f.get("type") == 2]
    # The stop's status, then the version answer: the decoder tells them apart.
    assert [f["name"] for f in replies] == ["feedback", "firmware_version"], replies
    assert "temperature" not in replies[1] and "position" not in replies[1], replies[1]
    s = w.status()
    assert s["state"] == "ready" and s["fault"] is None, s
    assert all(m["temperature"] < 100 for m in s["motors"]), s["motors"]
