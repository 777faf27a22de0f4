#!/usr/bin/env bash
# The C++ client as an installed package: `cmake --install` of this build into a scratch prefix,
# then examples/cpp-client, a project of its own, configured with find_package(bytewrist CONFIG)
# against that prefix alone and built; the example runs and says it cannot reach a daemon. The
# install tree holds the client's headers and library and none of the daemon's modules. The build
# stays in $BUILD/cpp-client/example for the system test that moves the emulated wrist with it.
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:?SRC must name the source tree}
fail() { echo "cpp_client_package: $*" >&2; exit 1; }
top=$BUILD/cpp-client
prefix=$top/prefix
rm -rf "$top"
mkdir -p "$top"
cmake --install "$BUILD" --prefix "$prefix" >"$top/install.log" 2>&1 ||
  fail "cmake --install failed: $(tail "$top/install.log")"
for path in include/bytewrist/ipc/client.hpp include/bytewrist/ipc/trajectory_chunks.hpp \
  include/bytewrist/ipc/socket_paths.hpp \
  include/bytewrist/base/expected.hpp lib/libbytewrist_client.a lib/cmake/bytewrist/bytewrist-config.cmake; do
  [ -e "$prefix/$path" ] || fail "$path is not installed"
done
extra=$(cd "$prefix/include/bytewrist" && find . -name '*.hpp' | sort | grep -v -e '^./ipc/client.hpp$' \
  -e '^./ipc/trajectory_chunks.hpp$' -e '^./ipc/socket_paths.hpp$' -e '^./base/expected.hpp$' \
  -e '^./base/timed_pose.hpp$' || true)
[ -z "$extra" ] || fail "headers beyond the client's are installed: $extra"
echo "installed: the client's 4 headers, lib/libbytewrist_client.a, lib/cmake/bytewrist/"

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Only the scratch prefix: the example must not see the source tree or the build tree.
# A sanitized build's library needs its sanitizer's runtime in the example too ($SANITIZER_FLAGS).
cmake -S "$SRC/examples/cpp-client" -B "$top/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" -DCMAKE_CXX_FLAGS="${SANITIZER_FLAGS:-}" \
  -DCMAKE_EXE_LINKER_FLAGS="${SANITIZER_FLAGS:-}" >"$top/configure.log" 2>&1 ||
  fail "configuring examples/cpp-client failed: $(tail -20 "$top/configure.log")"
grep -q "^bytewrist_DIR:PATH=$prefix/lib/cmake/bytewrist$" "$top/example/CMakeCache.txt" ||
  fail "the example found another bytewrist package: $(grep bytewrist_DIR "$top/example/CMakeCache.txt")"
cmake --build "$top/example" >"$top/build.log" 2>&1 || fail "building the example failed: $(tail -30 "$top/build.log")"
echo "examples/cpp-client built against find_package(bytewrist CONFIG) in the scratch prefix"

set +e
"$top/example/move-wrist" "$top/none.sock" 0 0.1 0 >"$top/run.out" 2>&1
rc=$?
set -e
[ "$rc" -eq 1 ] && grep -q "^move-wrist: connect: .*none.sock" "$top/run.out" ||
  fail "move-wrist without a daemon: exit $rc, $(cat "$top/run.out")"
echo "move-wrist without a daemon: exit 1, $(cat "$top/run.out")"
