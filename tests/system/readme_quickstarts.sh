#!/usr/bin/env bash
# The README's quick starts work as written: every fenced block after a line
# `<!-- quickstart: NAME -->` is taken from README.md as it stands and run, in the order a reader
# takes them (try-start, try-command, python, cpp, try-stop: the README says to stop the emulated
# wrist once done with the clients), in one bash (so the programs one block starts in the
# background are there for the next), from a
# scratch checkout (build/ is this build, examples/ config/ python/ the source tree's) with HOME a
# scratch folder. The emulated wrist of "Try it without hardware" runs natively over the emulated
# USB-CAN module's pseudo-terminal; the Python and C++ blocks command it. A block whose command
# fails, or a missing block, fails the test. Standing in for an install: PYTHONPATH names the
# tree's python/, and CMAKE_PREFIX_PATH a scratch `cmake --install` of this build.
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:?SRC must name the source tree}
fail() { echo "readme_quickstarts: FAIL: $*" >&2; exit 1; }
expected="try-start try-command python cpp try-stop"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
blocks=$tmp/blocks
mkdir -p "$blocks" "$tmp/home" "$tmp/checkout"
python3 - "$SRC/README.md" "$blocks" <<'PY'
import re, sys
lines = open(sys.argv[1], encoding="utf-8").read().split("\n")
count = 0
for i, line in enumerate(lines):
    marker = re.fullmatch(r"<!-- quickstart: ([a-z0-9-]+) -->", line.strip())
    if not marker:
        continue
    if i + 1 >= len(lines) or lines[i + 1].strip() != "```sh":
        sys.exit("README.md:%d: the marker %s is not followed by a ```sh block" % (i + 1, marker[1]))
    end = next((j for j in range(i + 2, len(lines)) if lines[j].strip() == "```"), None)
    if end is None:
        sys.exit("README.md:%d: the block of %s does not end" % (i + 2, marker[1]))
    count += 1
    with open("%s/%s.sh" % (sys.argv[2], marker[1]), "x") as out:  # each name once
        out.write("\n".join(lines[i + 2:end]) + "\n")
PY
found=$(cd "$blocks" && ls | sed 's/\.sh$//' | sort | xargs)
[[ "$found" == "$(xargs -n1 <<<"$expected" | sort | xargs)" ]] ||
  fail "README.md's quick-start blocks are '$found', expected '$expected'"

for dir in examples config python; do ln -s "$SRC/$dir" "$tmp/checkout/$dir"; done
# build/: this build's programs, the emulator behind a wrapper that gives its drives SCHED_FIFO 90 as
# the system kit does (--rt-priority): this shared host stalls a normal process for up to 200 ms,
# which real drives never do. As root here, the daemon takes its own SCHED_FIFO.
mkdir -p "$tmp/checkout/build/tools"
ln -s "$BUILD/src" "$tmp/checkout/build/src"
ln -s "$BUILD/tools/bytewristctl" "$tmp/checkout/build/tools/bytewristctl"
printf '#!/bin/sh\nexec "%s" "$@" --rt-priority 90\n' "$BUILD/tools/bytewrist-emu" \
  > "$tmp/checkout/build/tools/bytewrist-emu"
chmod +x "$tmp/checkout/build/tools/bytewrist-emu"
cmake --install "$BUILD" --prefix "$tmp/prefix" > "$tmp/install.log" 2>&1 ||
  fail "cmake --install: $(tail "$tmp/install.log")"

# The driver: each block in turn, in this one shell; the first failing command ends the run,
# naming its block.
driver=$tmp/driver.sh
{
  echo 'set -eE -o pipefail'
  echo 'trap '\''echo "readme_quickstarts: block $block: \"$BASH_COMMAND\" failed" >&2'\'' ERR'
  echo 'trap '\''kill $(jobs -p) 2> /dev/null || true; wait'\'' EXIT'
  echo 'trap "exit 143" TERM'
  for name in $expected; do
    echo "block=$name; echo \"== \$block\""
    echo "source '$blocks/$name.sh'"
  done
} > "$driver"

cd "$tmp/checkout"
launcher=()
command -v ccache > /dev/null && launcher=(CMAKE_CXX_COMPILER_LAUNCHER=ccache)
set +e
env "${launcher[@]}" HOME=$tmp/home PYTHONPATH=$SRC/python CMAKE_PREFIX_PATH=$tmp/prefix PYTHONDONTWRITEBYTECODE=1 \
  timeout 600 bash "$driver" > "$tmp/out" 2>&1
rc=$?
set -e
if [[ $rc -ne 0 ]]; then
  tail -60 "$tmp/out" >&2
  fail "the README's quick starts exited $rc"
fi
[[ $(grep -c '^reached ' "$tmp/out") -eq 2 ]] || fail "the Python and C++ blocks did not both reach the pose: $(cat "$tmp/out")"
grep -E '^== |^reached |state' "$tmp/out"
echo "README: the quick starts $expected ran as written against the emulated wrist"
