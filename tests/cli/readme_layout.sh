#!/usr/bin/env bash
# The README's Layout section matches the tree: its module table names exactly the modules that
# src/CMakeLists.txt declares (each with its header folder), and its folder table names every
# top-level folder the repository tracks, and no folder that does not exist.
set -euo pipefail
cd "${SRC:?}"
fail() { echo "FAIL: $*" >&2; exit 1; }
layout=$(awk '/^## Layout/{on=1; next} /^## /{on=0} on' README.md)
[ -n "$layout" ] || fail "README.md has no Layout section"

declared=$(sed -n 's/^bytewrist_module(\([a-z]*\).*/\1/p' src/CMakeLists.txt | sort)
listed=$(sed -n 's/^| `\([a-z]*\)` | .*/\1/p' <<<"$layout" | sort)
[ "$declared" = "$listed" ] || fail "modules declared: $(echo $declared); in the README's table: $(echo $listed)"
for module in $declared; do
  [ -d "include/bytewrist/$module" ] || fail "module $module has no include/bytewrist/$module/"
done
[ "$(ls -d include/bytewrist/*/ | xargs -n1 basename | sort)" = "$declared" ] ||
  fail "include/bytewrist/ holds folders that are no module: $(ls include/bytewrist)"

folders=$(git ls-files | grep / | cut -d/ -f1 | sort -u)
for folder in $folders; do
  grep -q "\`$folder/\|\`$folder\`\|\`$folder/[^\`]*\`" <<<"$layout" || fail "the Layout section does not name $folder/"
done
for named in $(grep -o '^| `[^`]*`' <<<"$layout" | sed 's/^| `//; s/`$//' | grep /); do
  [[ "$named" == *"<"* ]] || [ -e "$named" ] || fail "the Layout section names $named, which does not exist"
done
echo "README Layout: $(wc -w <<<"$declared") modules and $(wc -w <<<"$folders") top-level folders match the tree"
