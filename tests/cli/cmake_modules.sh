#!/usr/bin/env bash
# The module rules of cmake/modules.cmake hold: a module that names a dependency that is not a
# declared module stops the configure, naming it; a module compiles against the headers of the
# modules it names; and it cannot include the headers of a module it does not name (its include root
# holds only its own header folder and those of its dependencies).
set -euo pipefail
src=${SRC:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# A scratch project with the real module function: modules a and b (b uses a), and c.
project() {  # project DIR B_DEPS B_INCLUDES
  mkdir -p "$1/include/bytewrist/"{a,b,c} "$1/src/"{a,b,c}
  echo 'inline int a_value() { return 1; }' >"$1/include/bytewrist/a/a.hpp"
  echo 'inline int c_value() { return 3; }' >"$1/include/bytewrist/c/c.hpp"
  echo 'int b_value();' >"$1/include/bytewrist/b/b.hpp"
  printf '#include "bytewrist/b/b.hpp"\n#include "%s"\nint b_value() { return 2; }\n' "$3" >"$1/src/b/b.cpp"
  cat >"$1/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(modules_check LANGUAGES CXX)
include($src/cmake/modules.cmake)
bytewrist_module(a HEADER_ONLY)
bytewrist_module(c HEADER_ONLY)
bytewrist_module(b SOURCES b.cpp DEPS $2)
CMAKE
}

project "$tmp/typo" "aa" "bytewrist/a/a.hpp"
if cmake -S "$tmp/typo" -B "$tmp/typo/build" >"$tmp/typo.log" 2>&1; then
  fail "a misspelled dependency configured: $(cat "$tmp/typo.log")"
fi
grep -q "DEPS names 'aa'" "$tmp/typo.log" || fail "the configure error does not name 'aa': $(cat "$tmp/typo.log")"
echo "a misspelled module dependency stops the configure, naming it"

project "$tmp/good" "a" "bytewrist/a/a.hpp"
cmake -S "$tmp/good" -B "$tmp/good/build" >"$tmp/good.log" 2>&1 || fail "configure: $(cat "$tmp/good.log")"
cmake --build "$tmp/good/build" >>"$tmp/good.log" 2>&1 || fail "a module did not build against its dependency: $(cat "$tmp/good.log")"
echo "a module builds against the headers of the modules it names"

project "$tmp/hidden" "a" "bytewrist/c/c.hpp"
cmake -S "$tmp/hidden" -B "$tmp/hidden/build" >"$tmp/hidden.log" 2>&1 || fail "configure: $(cat "$tmp/hidden.log")"
if cmake --build "$tmp/hidden/build" >>"$tmp/hidden.log" 2>&1; then
  fail "a module included the header of a module it does not name"
fi
grep -q 'bytewrist/c/c.hpp' "$tmp/hidden.log" || fail "the build failed for another reason: $(cat "$tmp/hidden.log")"
echo "a module cannot include the headers of a module it does not name"
