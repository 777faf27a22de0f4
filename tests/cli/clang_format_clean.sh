#!/usr/bin/env bash
# Every C++ source and header of the project is clang-format clean (.clang-format at the top).
set -euo pipefail
cd "${SRC:?}"
mapfile -t files < <(find src include tools tests bench -name '*.cpp' -o -name '*.hpp' | sort)
[ "${#files[@]}" -gt 50 ] || { echo "FAIL: only ${#files[@]} C++ files found" >&2; exit 1; }
clang-format --dry-run -Werror "${files[@]}"
echo "clang-format: ${#files[@]} files clean"
