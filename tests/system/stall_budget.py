"""The suite's stall budget (ctest's system.stall_log_reset before the system tests and
system.zz_stall_budget after them): every stall the kit excused is a line of the stall log
(bytewrist_kit.STALL_LOG); more than the budget in one run fails it, whatever each test said.
  stall_budget.py reset           empty the log
  stall_budget.py check BUDGET    print each excuse and the total; fail above BUDGET"""

import os
import sys

STALL_LOG = os.environ.get("BYTEWRIST_STALL_LOG") or os.path.join(
    os.environ.get("BUILD", "build"), "system-stalls.log")


def main(argv):
    if argv[1:] == ["reset"]:
        open(STALL_LOG, "w").close()
        return 0
    if len(argv) != 3 or argv[1] != "check":
        print(__doc__, file=sys.stderr)
        return 2
    budget = int(argv[2])
    try:
        with open(STALL_LOG) as f:
            excuses = [line.rstrip("\n") for line in f if line.strip()]
    except FileNotFoundError:
        excuses = []
    for line in excuses:
        print("stall excused: " + line.replace("\t", "  "))
    print("stall budget: %d host stalls excused in this run (budget %d)" % (len(excuses), budget))
    return 0 if len(excuses) <= budget else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
