#!/usr/bin/env bash
# The systemd files as installed: `cmake --install` into a scratch root, then, offline against that
# root (no systemd needs to run here),
#   - systemd-analyze verify of bytewrist@left.service (its ExecStart must exist in the root) and of
#     bytewrist-restart@left.service, its OnFailure= restart with the start limit,
#   - systemd-analyze security --offline of both: overall exposure at most 2.5, printed,
#   - systemd-sysusers creates the bytewrist user, systemd-tmpfiles creates /run/bytewrist and
#     /var/lib/bytewrist owned by it, mode 0750.
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
fail() { echo "systemd_units: $*" >&2; exit 1; }

prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$BUILD/CMakeCache.txt")
DESTDIR=$root cmake --install "$BUILD" >/dev/null
unit_dir=$root$prefix/lib/systemd/system
for unit in bytewrist@.service bytewrist-restart@.service; do
  [ -f "$unit_dir/$unit" ] || fail "cmake --install put no $unit in $prefix/lib/systemd/system"
done
grep -qx 'OnFailure=bytewrist-restart@%i.service' "$unit_dir/bytewrist@.service" ||
  fail "the wrist's unit does not restart through bytewrist-restart@%i"
[ -x "$root$prefix/bin/bytewristd" ] || fail "cmake --install put no bytewristd in $prefix/bin (is it built?)"
grep -qx "ExecStart=$prefix/bin/bytewristd --config /etc/bytewrist/%i.yaml --socket /run/bytewrist/%i.sock" \
  "$unit_dir/bytewrist@.service" || fail "installed unit does not start $prefix/bin/bytewristd"

# The targets and services the unit orders itself against, from the system's own unit directory.
mkdir -p "$root/usr/lib/systemd/system" "$root/etc"
cp -rn /lib/systemd/system/. "$root/usr/lib/systemd/system/"
cp "$root/etc/bytewrist/example.yaml" "$root/etc/bytewrist/left.yaml"
# The commands the restart unit runs, where a Debian system has them.
mkdir -p "$root/bin"
cp /bin/sh /bin/sleep /bin/systemctl "$root/bin/"

for unit in bytewrist@left.service bytewrist-restart@left.service; do
  verify_output=$(systemd-analyze verify --man=no --root="$root" "$unit" 2>&1) ||
    fail "systemd-analyze verify $unit failed: $verify_output"
  if grep -q bytewrist <<<"$verify_output"; then
    fail "systemd-analyze verify $unit complained: $verify_output"
  fi
  echo "systemd-analyze verify $unit: ok"
done

for unit in bytewrist@left.service bytewrist-restart@left.service; do
  security=$(systemd-analyze security --offline=true --root="$root" --no-pager "$unit" 2>&1) ||
    fail "systemd-analyze security $unit failed: $security"
  exposure=$(sed -n "s/.*Overall exposure level for $unit: \([0-9.]*\).*/\1/p" <<<"$security")
  [ -n "$exposure" ] || fail "no exposure level in: $security"
  echo "systemd-analyze security $unit: exposure $exposure (limit 2.5)"
  grep '✗' <<<"$security" | sed 's/^/  /' || true
  awk -v e="$exposure" 'BEGIN { exit !(e <= 2.5) }' || fail "$unit: exposure $exposure is above 2.5"
done

systemd-sysusers --root="$root" bytewrist.conf >/dev/null 2>&1 || fail "systemd-sysusers rejected bytewrist.conf"
entry=$(grep '^bytewrist:' "$root/etc/passwd") || fail "systemd-sysusers created no bytewrist user"
uid=$(cut -d: -f3 <<<"$entry")
systemd-tmpfiles --root="$root" --create bytewrist.conf || fail "systemd-tmpfiles rejected bytewrist.conf"
for dir in /run/bytewrist /var/lib/bytewrist; do
  [ "$(stat -c '%u %a' "$root$dir")" = "$uid 750" ] || fail "$dir is $(stat -c '%u %a' "$root$dir"), want uid $uid mode 750"
done
echo "sysusers and tmpfiles: user bytewrist (uid $uid), /run/bytewrist and /var/lib/bytewrist 0750"
