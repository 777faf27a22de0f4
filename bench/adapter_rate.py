"""The loop's rate over the maker's USB-CAN module against the same loop over vcan, in one run.

  bench/adapter_rate.py OUT [--seconds S] [--rates 100,200,250,333,500]

For each rate: bytewrist-bench-loop (the daemon's own loop and start-up, enabled, following a slow
circle) against three emulated drives, first behind the emulated module on a pseudo-terminal
(bytewrist-emu --adapter-pty: the serial line at 921600 baud, the CAN bus at 1 Mbit/s, USB delivery
in 1 ms frames), natively on this host; then the same on vcan0 inside tools/vcan-run. Writes
OUT/adapter-rate.md (the table) and OUT/adapter-rate.json. bench-loop takes --rate beyond what
bytewristd accepts over the module, to show where it stops holding. It reports; it never fails on a
number.
"""

import argparse
import json
import os
import subprocess
import sys

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(TOP, "tests", "system"))
import bytewrist_kit as kit  # noqa: E402

BENCH_LOOP = os.path.join(kit.BUILD, "bench", "bytewrist-bench-loop")


def say(text):
    print("adapter-rate: " + text, file=sys.stderr, flush=True)


def rate_config(work, interface):
    """The shipped config on `interface`, at a rate the module carries (bench-loop sets the rate),
    with a margin covering one cycle's motion at the lowest rate measured."""
    return kit.Config(work, name="rate.yaml", can={"interface": interface},
                      loop={"rate_hz": 100}, workspace={"margin": 0.06})


def parse(output):
    """bench-loop's report as a dict: state, fault, cycles, overruns, reply_misses, wake p99."""
    result = {"state": None, "fault": None}
    for line in output.splitlines():
        words = line.split()
        if not words:
            continue
        if words[0] == "bus":
            result["state"] = words[-1]
        elif words[0] == "fault":
            result["fault"] = line[len("fault "):]
        elif words[0] == "loop":
            pairs = dict(zip(words[1::2], words[2::2]))
            for key in ("cycles", "overruns", "reply_misses", "tx", "rx"):
                result[key] = int(pairs[key])
        elif words[0] == "wake_late_us":
            result["wake_late_p99_us"] = float(dict(zip(words[1::2], words[2::2]))["p99"])
    return result


def run_bench(config, bus, rate, seconds, log):
    argv = [BENCH_LOOP, "--config", config.path, "--bus", bus, "--rate", str(rate),
            "--seconds", str(seconds), "--priority", "80"]
    with open(log, "w") as f:
        done = subprocess.run(argv, stdout=subprocess.PIPE, stderr=f, text=True,
                              timeout=seconds + 60)
    result = parse(done.stdout)
    result["exit"] = done.returncode
    return result


def measure(work, out, transport, rates, seconds):
    """Each rate over `transport` ("module": natively on a pty; "vcan": on vcan0)."""
    results = {}
    for rate in rates:
        device = work.file("ttyRS")
        interface = "robstride-usb:" + device if transport == "module" else kit.IFACE
        config = rate_config(work, interface)
        args = ["--adapter-pty", device] if transport == "module" else []
        emulator = kit.Emulator(work, config, name="emu-%s-%d" % (transport, rate),
                                iface=kit.IFACE, adapter_pty=device if args else None)
        try:
            results[rate] = run_bench(config, interface, rate, seconds,
                                      os.path.join(out, "bench-%s-%d.log" % (transport, rate)))
        finally:
            emulator.kill()
        say("%s %d Hz: %s" % (transport, rate, results[rate]))
    return results


def cell(r):
    if r.get("cycles") is None:
        return "did not run (exit %s)" % r.get("exit")
    text = "%d / %d (%.1f %%) / %d" % (r["overruns"], r["reply_misses"],
                                       100.0 * r["reply_misses"] / max(1, 3 * r["cycles"]),
                                       r["cycles"])
    if r.get("fault"):
        text += ", fault: " + r["fault"].split(":")[0]
    return text


def table(module, vcan, seconds):
    lines = ["| rate | over the module (native): overruns / reply misses (of replies) / cycles "
             "| over vcan (user-mode Linux): overruns / reply misses / cycles |",
             "|---|---|---|"]
    for rate in sorted(module):
        lines.append("| %d Hz | %s | %s |" % (rate, cell(module[rate]),
                                              cell(vcan.get(rate, {}))))
    return "\n".join(lines) + "\n\n%g s measured at each rate, after a 1 s warm-up.\n" % seconds


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--rates", default="100,200,250,333,500")
    parser.add_argument("--transport", choices=("both", "module", "vcan"), default="both")
    args = parser.parse_args()
    rates = [int(r) for r in args.rates.split(",")]
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    work = kit.Workdir()
    if args.transport == "vcan":  # the inner run, inside tools/vcan-run
        results = measure(work, out, "vcan", rates, args.seconds)
        with open(os.path.join(out, "vcan.json"), "w") as f:
            json.dump(results, f)
        return
    module = measure(work, out, "module", rates, args.seconds)
    vcan = {}
    if args.transport == "both":
        subprocess.run([os.path.join(TOP, "tools", "vcan-run"), "--", "/usr/bin/python3",
                        os.path.abspath(__file__), out, "--seconds", str(args.seconds),
                        "--rates", args.rates, "--transport", "vcan"], check=False)
        try:
            with open(os.path.join(out, "vcan.json")) as f:
                vcan = {int(k): v for k, v in json.load(f).items()}
        except (OSError, ValueError):
            say("no vcan results (see the output above)")
    with open(os.path.join(out, "adapter-rate.json"), "w") as f:
        json.dump({"module": module, "vcan": vcan}, f, indent=1)
    text = table(module, vcan, args.seconds)
    with open(os.path.join(out, "adapter-rate.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
