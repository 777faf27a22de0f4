#!/usr/bin/env python3
"""What the daemon did on the bus after a fault, and when: the candump -L capture (its kernel
timestamps), decoded frame by frame by `bytewristctl decode --json` (one object per non-empty
candump line), lined up against the moment of the injection (the emulator's "injected: LINE" log
line, same wall clock as candump). Prints one JSON object; the fault suite asserts on it and
docs/SAFETY.md quotes it. Used by tests/vcan/lib/scenarios.bash.

  bus_timeline.py reaction BUS DECODED EMU_LOG INJECTION PERIOD_S [MOTOR]
      t0 = the injection; the reaction = the first damping frame (type 1, kp = 0) or stop frame
      (type 4) the daemon sent after t0; per motor, its first stop frame and its first reset
      status after t0; with MOTOR, the last status that motor sent before the reaction.
  bus_timeline.py last-frame BUS DECODED PERIOD_S
      the time of the last frame the daemon sent (types 1, 3, 4 to a motor) and, per motor, the
      first status or report after it that shows reset mode (canTimeout after a SIGKILL).
  bus_timeline.py recorder-latch RECORDER T_MONO
      from the flight recorder the daemon wrote when the fault latched (one row per cycle, its
      monotonic time and state): how many cycles after T_MONO (a CLOCK_MONOTONIC time taken by
      the test, e.g. from /proc/uptime) the fault latched.
"""
import datetime
import json
import re
import sys

DAEMON_REQUESTS = {1, 3, 4}


def frames(bus_path, decoded_path):
    lines = [line for line in open(bus_path, errors="replace") if line.strip()]
    objects = [json.loads(line) for line in open(decoded_path)]
    if len(lines) != len(objects):
        sys.exit(f"{len(lines)} candump lines but {len(objects)} decoded objects")
    out = []
    for line, obj in zip(lines, objects):
        stamp = re.match(r"\((\d+\.\d+)\)", line)
        if stamp is None or obj.get("type") is None:
            continue  # a marker frame, a partial last line: not RobStride traffic
        obj["t"] = float(stamp.group(1))
        out.append(obj)
    return out


def injection_time(emu_log, injection):
    stamp = None
    pattern = re.compile(r"^\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d+)\].*injected: (.*)$")
    for line in open(emu_log, errors="replace"):
        match = pattern.match(line.rstrip("\n"))
        if match and match.group(2) == injection:
            stamp = match.group(1)
    if stamp is None:
        sys.exit(f"no 'injected: {injection}' line in {emu_log}")
    # spdlog prints local time, candump the epoch: both are the same kernel's CLOCK_REALTIME.
    return datetime.datetime.strptime(stamp, "%Y-%m-%d %H:%M:%S.%f").timestamp()


def from_daemon(f):
    return f["type"] in DAEMON_REQUESTS and f.get("name") != "feedback"


def is_status(f):
    return f["type"] in (2, 24) and "mode" in f


def cycles(dt, period):
    return None if dt is None else round(dt / period, 1)


def reaction(bus, decoded, emu_log, injection, period, motor=None):
    all_frames = frames(bus, decoded)
    t0 = injection_time(emu_log, injection)
    after = [f for f in all_frames if f["t"] >= t0]
    react = next((f for f in after if from_daemon(f) and
                  (f["type"] == 4 or (f["type"] == 1 and f.get("kp") == 0))), None)
    result = {"injection": injection, "period_s": period, "t0": t0}
    if react is None:
        result["reacted"] = False
        return result
    result["reacted"] = True
    result["reaction"] = "damping" if react["type"] == 1 else "stop"
    result["reaction_s"] = round(react["t"] - t0, 4)
    result["reaction_cycles"] = cycles(react["t"] - t0, period)
    evidence = next((f for f in after if (is_status(f) and f.get("faults")) or f["type"] == 21),
                    None)
    if evidence is not None and evidence["t"] <= react["t"]:
        result["fault_on_bus_cycles"] = cycles(evidence["t"] - t0, period)
        result["reaction_after_fault_on_bus_cycles"] = cycles(react["t"] - evidence["t"], period)
    stops, resets = {}, {}
    for m in (1, 2, 3):
        stop = next((f for f in after if f["type"] == 4 and f["motor"] == m and from_daemon(f)),
                    None)
        stops[m] = cycles(stop["t"] - t0, period) if stop else None
        if stop:
            reset = next((f for f in after if is_status(f) and f["motor"] == m and
                          f["t"] >= stop["t"] and f["mode"] == "reset"), None)
            resets[m] = cycles(reset["t"] - t0, period) if reset else None
    result["stop_cycles"] = stops
    result["reset_cycles"] = resets
    if motor is not None:
        last = [f for f in all_frames if is_status(f) and f["motor"] == motor and
                f["t"] < react["t"]]
        if last:
            result["last_status_of_motor_s"] = round(last[-1]["t"] - t0, 4)
            result["reaction_after_last_status_cycles"] = cycles(react["t"] - last[-1]["t"],
                                                                 period)
    return result


def last_frame(bus, decoded, period):
    all_frames = frames(bus, decoded)
    sent = [f for f in all_frames if from_daemon(f)]
    if not sent:
        sys.exit("the daemon sent nothing")
    t_last = sent[-1]["t"]
    result = {"last_daemon_frame": t_last, "period_s": period, "reset_s": {}, "reset_cycles": {}}
    for m in (1, 2, 3):
        reset = next((f for f in all_frames if f["t"] > t_last and is_status(f) and
                      f["motor"] == m and f["mode"] == "reset"), None)
        run_before = [f for f in all_frames if f["t"] > t_last and is_status(f) and
                      f["motor"] == m and f["mode"] == "run" and
                      (reset is None or f["t"] < reset["t"])]
        result["reset_s"][m] = round(reset["t"] - t_last, 4) if reset else None
        result["reset_cycles"][m] = cycles(reset["t"] - t_last, period) if reset else None
        result.setdefault("run_reports_after_last_frame", {})[m] = len(run_before)
    return result


FAULT_STATE = 4  # DaemonState::fault in the recorder's numeric state column


def recorder_latch(recorder, t_mono):
    import csv
    rows = [r for r in csv.DictReader(open(recorder))]
    after = [r for r in rows if float(r["t_s"]) >= t_mono]
    latch = next((i for i, r in enumerate(after) if int(float(r["state"])) == FAULT_STATE), None)
    if latch is None:
        # The recorder freezes in the cycle that latches, before recording it: the dump ends with
        # the cycle before the latch.
        return {"latched_in_dump": False, "latch_cycles": len(after) + 1}
    return {"latched_in_dump": True, "latch_cycles": latch + 1}


def main(argv):
    if len(argv) >= 6 and argv[1] == "reaction":
        motor = int(argv[7]) if len(argv) > 7 else None
        print(json.dumps(reaction(argv[2], argv[3], argv[4], argv[5], float(argv[6]), motor)))
    elif len(argv) == 5 and argv[1] == "last-frame":
        print(json.dumps(last_frame(argv[2], argv[3], float(argv[4]))))
    elif len(argv) == 4 and argv[1] == "recorder-latch":
        print(json.dumps(recorder_latch(argv[2], float(argv[3]))))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
