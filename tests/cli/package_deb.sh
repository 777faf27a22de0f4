#!/usr/bin/env bash
# The .deb: CPack builds it from the build directory (into a scratch directory), and its file list
# holds the programs, the unit, the sysusers/tmpfiles entries, the example config, the Python client
# and the docs under /usr and /etc; the unit inside starts /usr/bin/bytewristd; the control part
# declares library dependencies and marks the config as a conffile. Then the extracted package's
# programs run as a new user runs them: no --config, no --socket, no $BYTEWRIST_SOCKET, from a
# directory outside the checkout. bytewristctl ik answers from the package's example config,
# status fails only because no daemon listens at the default socket, bytewristd and bytewrist-emu
# print their usage; and an edit of the extracted example shows in both verbs (they read the
# package's file, not the checkout's config the build was made from).
# For a cross build: BUILD=build-arm64 DEB_ARCH=arm64 RUN_WITH=qemu-aarch64-static (tools/arm64-test).
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
arch=${DEB_ARCH:-$(dpkg --print-architecture)}
read -r -a run_with <<<"${RUN_WITH:-}"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "package_deb: $*" >&2; exit 1; }

cpack --config "$BUILD/CPackConfig.cmake" -G DEB -B "$out" >"$out/cpack.log" 2>&1 ||
  fail "cpack failed: $(cat "$out/cpack.log")"
debs=("$out"/bytewrist_*.deb)
[ -f "${debs[0]}" ] || fail "cpack wrote no bytewrist_*.deb: $(cat "$out/cpack.log")"
deb=${debs[0]}
echo "built $(basename "$deb") ($(stat -c %s "$deb") bytes)"

contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
# The live view where the build has it (a cross build leaves it out).
view=()
[ ! -x "$BUILD/tools/bytewrist-view" ] || view=(bytewrist-view)
for path in "${view[@]/#/./usr/bin/}" ./usr/bin/bytewristd ./usr/bin/bytewristctl ./usr/bin/bytewrist-emu \
  ./usr/lib/systemd/system/bytewrist@.service ./usr/lib/systemd/system/bytewrist-restart@.service \
  ./usr/lib/sysusers.d/bytewrist.conf \
  ./usr/lib/tmpfiles.d/bytewrist.conf ./etc/bytewrist/example.yaml \
  ./usr/lib/python3/dist-packages/bytewrist_client.py ./usr/share/doc/bytewrist/README.md \
  ./usr/lib/python3/dist-packages/bytewrist/__init__.py ./usr/lib/python3/dist-packages/bytewrist/aio.py \
  ./usr/lib/python3/dist-packages/bytewrist/py.typed ./usr/sbin/bytewrist-post-install \
  ./usr/include/bytewrist/ipc/client.hpp ./usr/lib/cmake/bytewrist/bytewrist-config.cmake \
  ./usr/lib/libbytewrist_client.a ./usr/share/bytewrist/80-bytewrist-can.network; do
  grep -qx -- "$path" <<<"$contents" || fail "$path is not in the package"
done
echo "file list holds the programs, units, config, clients and docs"
[ "$(dpkg-deb -f "$deb" Architecture)" = "$arch" ] ||
  fail "the package is for $(dpkg-deb -f "$deb" Architecture), not $arch"

dpkg-deb -x "$deb" "$out/root"
grep -q '^ExecStart=/usr/bin/bytewristd ' "$out/root/usr/lib/systemd/system/bytewrist@.service" ||
  fail "the packaged unit does not start /usr/bin/bytewristd"

dpkg-deb -e "$deb" "$out/control"
grep -qx /etc/bytewrist/example.yaml "$out/control/conffiles" || fail "example.yaml is not a conffile"
depends=$(sed -n 's/^Depends: //p' "$out/control/control")
for dep in libc6 libstdc++6 systemd; do
  grep -q "$dep" <<<"$depends" || fail "Depends lacks $dep: $depends"
done
grep -qx '  /usr/sbin/bytewrist-post-install' "$out/control/postinst" ||
  fail "postinst does not run bytewrist-post-install"
grep -q '^systemd-sysusers "$prefix/lib/sysusers.d/bytewrist.conf"' "$out/root/usr/sbin/bytewrist-post-install" &&
  grep -qx 'prefix=/usr' "$out/root/usr/sbin/bytewrist-post-install" ||
  fail "bytewrist-post-install does not create the service user from /usr/lib/sysusers.d"
echo "Depends: $depends"

# The extracted package's programs, as a new user runs them.
unset BYTEWRIST_SOCKET
root=$out/root
ctl=$root/usr/bin/bytewristctl
example=$root/etc/bytewrist/example.yaml
mkdir "$out/cwd"
cd "$out/cwd"
# The installed example is for a robot's bus (other programs' frames foreign there), and otherwise
# the repository's config.
grep -q '^  interface: can0 ' "$example" || fail "the installed example does not name can0"
grep -q '^  local_frames: foreign ' "$example" || fail "the installed example trusts local frames"
robot_lines='^  \(interface\|local_frames\):'
diff <(grep -v "$robot_lines" "$example") <(grep -v "$robot_lines" "$SRC/config/bytewrist.yaml") >/dev/null ||
  fail "the installed example differs from config/bytewrist.yaml beyond its interface and local frames"
# run CMD...: CMD's exit status in $rc, stdout and stderr in $out/stdout, $out/stderr.
run() {
  set +e
  "${run_with[@]}" "$@" >"$out/stdout" 2>"$out/stderr"
  rc=$?
  set -e
}

run "$ctl" ik 0 0.3 0 --json
[ "$rc" -eq 0 ] || fail "usr/bin/bytewristctl ik 0 0.3 0 exited $rc: $(cat "$out/stderr")"
python3 - "$out/stdout" <<'PY' || fail "usr/bin/bytewristctl ik 0 0.3 0: not a sane answer: $(cat "$out/stdout")"
import json, math, sys
lines = open(sys.argv[1]).read().splitlines()
assert len(lines) == 1, lines
o = json.loads(lines[0])
assert o["rpy"] == [0.0, 0.3, 0.0] and o["in_workspace"] is True, o
for key in ("theta", "phi", "motor"):
    assert len(o[key]) == 3 and all(math.isfinite(v) for v in o[key]), (key, o)
assert abs(o["theta"][0]) < 1e-9 and o["motor"][1] < 0 < o["motor"][2], o
PY
echo "usr/bin/bytewristctl ik 0 0.3 0: $(cat "$out/stdout")"

socket=$(sed -n 's/^  socket: *\([^ ]*\).*/\1/p' "$example")
[ "$socket" = /run/bytewrist/bytewrist.sock ] || fail "the example's ipc.socket is '$socket'"
run "$ctl" status
[ "$rc" -eq 3 ] || fail "usr/bin/bytewristctl status exited $rc, not 3 (daemon unreachable): $(cat "$out/stderr")"
[ "$(cat "$out/stderr")" = "bytewristctl: cannot reach the daemon at $socket: No such file or directory" ] ||
  fail "usr/bin/bytewristctl status: $(cat "$out/stderr")"
echo "usr/bin/bytewristctl status: exit 3, $(cat "$out/stderr")"

for program in bytewristd bytewrist-emu "${view[@]}"; do
  run "$root/usr/bin/$program" --help
  [ "$rc" -eq 0 ] || fail "usr/bin/$program --help exited $rc: $(cat "$out/stderr")"
  grep -q "^Usage: .*$program" "$out/stdout" || fail "usr/bin/$program --help: $(cat "$out/stdout")"
done
echo "usr/bin/bytewristd --help and usr/bin/bytewrist-emu --help: usage"
for program in bytewristd bytewristctl bytewrist-emu "${view[@]}"; do
  run "$root/usr/bin/$program" --version
  [ "$rc" -eq 0 ] && grep -Eqx "$program [0-9]+\.[0-9]+\.[0-9]+ \(commit [0-9a-f]{12}(-dirty)?, [A-Za-z]+ build\)" "$out/stdout" ||
    fail "usr/bin/$program --version: exit $rc, $(cat "$out/stdout") $(cat "$out/stderr")"
done
echo "--version: $(cat "$out/stdout")"

# The package's own example is what they read: motor 2 reversed and another socket in the extracted
# copy change the answers.
sed -i -e "s|^  socket: .*|  socket: $out/edited.sock|" \
  -e 's/{id: 2, model: RS05, direction: 1,/{id: 2, model: RS05, direction: -1,/' "$example"
run "$ctl" status
[ "$rc" -eq 3 ] && grep -q "cannot reach the daemon at $out/edited.sock:" "$out/stderr" ||
  fail "bytewristctl status did not take the socket of the package's example: exit $rc, $(cat "$out/stderr")"
run "$ctl" ik 0 0.3 0 --json
[ "$rc" -eq 0 ] && grep -q '"motor":\[0.0,0.28' "$out/stdout" ||
  fail "bytewristctl ik did not take motor 2's direction from the package's example: exit $rc, $(cat "$out/stdout") $(cat "$out/stderr")"
echo "an edit of the extracted example.yaml shows in status and ik: they read the package's config"
