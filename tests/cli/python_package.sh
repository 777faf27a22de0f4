#!/usr/bin/env bash
# The Python client as a package: a fresh virtual environment of the system's python3, then
# `pip install --no-index ./python` (no index, nothing fetched: the package builds with its own
# backend); its type hints pass mypy --strict; and from outside the tree the installed bytewrist,
# bytewrist.aio and bytewrist_client import, carry their type marker, and agree with the project's
# version. The environment stays in $BUILD/python-venv for the system test that drives the
# emulated wrist with it (system.clients).
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:?SRC must name the source tree}
fail() { echo "python_package: $*" >&2; exit 1; }
venv=$BUILD/python-venv
log=$BUILD/python-venv.log
rm -rf "$venv"
/usr/bin/python3 -m venv "$venv" >"$log" 2>&1 || fail "python3 -m venv failed (python3-venv): $(cat "$log")"
# A copy of the tree's python/ (pip builds in the source folder; the checkout stays clean).
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$SRC/python" "$work/python"
env -u PIP_FIND_LINKS "$venv/bin/pip" install --no-index "$work/python" >>"$log" 2>&1 ||
  fail "pip install --no-index ./python failed: $(tail -20 "$log")"
echo "pip install --no-index ./python into a fresh venv: $(grep -o 'Successfully installed .*' "$log")"

# The type hints hold: mypy --strict on the package (Debian's mypy; tools/setup installs it).
mypy --strict --no-incremental "$work/python/bytewrist" >"$work/mypy.log" 2>&1 ||
  fail "mypy --strict python/bytewrist: $(cat "$work/mypy.log")"
echo "mypy --strict: $(tail -1 "$work/mypy.log")"

version=$(sed -n 's/^project(bytewrist VERSION \([0-9.]*\) .*/\1/p' "$SRC/CMakeLists.txt")
cd "$work"
"$venv/bin/python" - "$version" <<'PY' || fail "the installed package is not what it should be"
import os, sys, typing
import bytewrist, bytewrist.aio, bytewrist_client
site = os.path.dirname(os.path.dirname(bytewrist.__file__))
assert site.endswith("site-packages") and sys.prefix in site, bytewrist.__file__
assert os.path.exists(os.path.join(site, "bytewrist", "py.typed")), "no py.typed"
assert bytewrist.__version__ == sys.argv[1], (bytewrist.__version__, sys.argv[1])
assert bytewrist_client.connect is bytewrist.connect and bytewrist_client.RequestRefused is bytewrist.RequestRefused
hints = typing.get_type_hints(bytewrist.Client.trajectory)
assert "points" in hints and "return" in hints, hints
assert callable(bytewrist.aio.connect) and callable(bytewrist.aio.send_chunks)
try:
    bytewrist.connect(os.path.join(os.getcwd(), "none.sock"))
except bytewrist.DaemonUnreachable as e:
    print("installed:", site, "version", bytewrist.__version__, "-", e)
else:
    raise AssertionError("connected to nothing")
PY
