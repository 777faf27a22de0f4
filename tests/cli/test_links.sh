#!/usr/bin/env bash
# Each module's unit-test binary links its own module and the test helpers only (GoogleTest, and the
# emulated motors that stand in for the hardware), never the umbrella of all modules or another
# module: so each test binary proves that its module builds and works alone. Reads the manifest that
# tests/CMakeLists.txt generates from the targets' real link libraries; every module but the
# header-only base has a test binary.
set -euo pipefail
manifest="${BUILD:?}/test-links.txt"
[ -s "$manifest" ] || { echo "FAIL: no link manifest at $manifest" >&2; exit 1; }
helpers=" bytewrist_emu GTest::gtest_main GTest::gmock GTest::gtest "
status=0 binaries=0
while read -r binary module libs; do
  [ -n "$binary" ] || continue
  binaries=$((binaries + 1))
  for lib in $libs; do
    if [ "$lib" != "$module" ] && [[ "$helpers" != *" $lib "* ]]; then
      echo "FAIL: $binary links $lib (only $module and the test helpers:$helpers)" >&2
      status=1
    fi
  done
done < "$manifest"
for module in $(sed -n 's/^bytewrist_module(\([a-z]*\) .*/\1/p' "${SRC:?}/src/CMakeLists.txt"); do
  [ "$module" = base ] && continue
  grep -q "^test_$module bytewrist_$module " "$manifest" || { echo "FAIL: module $module has no test binary" >&2; status=1; }
done
[ "$status" -eq 0 ] && echo "test links: $binaries test binaries, each its own module and the helpers only"
exit "$status"
