#!/usr/bin/env bash
# The .deb: CPack builds it from the build directory (into a scratch directory), and its file list
# holds the programs, the unit, the sysusers/tmpfiles entries, the example config, the Python client
# and the docs under /usr and /etc; the unit inside starts /usr/bin/bytewristd; the control part
# declares library dependencies and marks the config as a conffile.
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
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
for path in ./usr/bin/bytewristd ./usr/bin/bytewristctl ./usr/bin/bytewrist-emu \
  ./usr/lib/systemd/system/bytewrist@.service ./usr/lib/sysusers.d/bytewrist.conf \
  ./usr/lib/tmpfiles.d/bytewrist.conf ./etc/bytewrist/example.yaml \
  ./usr/lib/python3/dist-packages/bytewrist_client.py ./usr/share/doc/bytewrist/README.md \
  ./usr/share/bytewrist/80-bytewrist-can.network; do
  grep -qx -- "$path" <<<"$contents" || fail "$path is not in the package"
done
echo "file list holds the programs, units, config, client and docs"

dpkg-deb -x "$deb" "$out/root"
grep -q '^ExecStart=/usr/bin/bytewristd ' "$out/root/usr/lib/systemd/system/bytewrist@.service" ||
  fail "the packaged unit does not start /usr/bin/bytewristd"

dpkg-deb -e "$deb" "$out/control"
grep -qx /etc/bytewrist/example.yaml "$out/control/conffiles" || fail "example.yaml is not a conffile"
depends=$(sed -n 's/^Depends: //p' "$out/control/control")
for dep in libc6 libstdc++6 systemd; do
  grep -q "$dep" <<<"$depends" || fail "Depends lacks $dep: $depends"
done
grep -q 'systemd-sysusers /usr/lib/sysusers.d/bytewrist.conf' "$out/control/postinst" ||
  fail "postinst does not create the service user"
echo "Depends: $depends"
