#!/usr/bin/env bash
# docs/architecture.md matches the tree: the module table (under Modules) names exactly the modules
# that src/CMakeLists.txt declares, each with its folders and, as "uses", exactly the DEPS and LIBS
# it declares there; the Layout section's folder table names every top-level folder the repository
# tracks, and no folder that does not exist.
set -euo pipefail
cd "${SRC:?}"
fail() { echo "FAIL: $*" >&2; exit 1; }
doc=docs/architecture.md
section() { awk -v title="## $1" '$0 == title {on=1; next} /^## /{on=0} on' "$doc"; }
architecture=$(section Modules)
layout=$(section Layout)
[ -n "$architecture" ] || fail "$doc has no Modules section"
[ -n "$layout" ] || fail "$doc has no Layout section"

# Each bytewrist_module(...) call of src/CMakeLists.txt on one line: NAME DEPS ... LIBS ... SOURCES ...
modules=$(awk '/^bytewrist_module\(/{call=""; on=1} on{call=call" "$0} on && /\)/{print call; on=0}' \
  src/CMakeLists.txt | sed 's/^ *bytewrist_module(//; s/).*//; s/  */ /g')
declared=$(cut -d' ' -f1 <<<"$modules" | sort)
rows=$(grep '^| `[a-z]*` | ' <<<"$architecture" || true)
listed=$(sed -n 's/^| `\([a-z]*\)` | .*/\1/p' <<<"$rows" | sort)
[ "$declared" = "$listed" ] || fail "modules declared: $(echo $declared); in $doc's table: $(echo $listed)"

# words_after KEYWORD "CALL": the words that follow KEYWORD up to the next keyword.
words_after() {
  awk -v key="$1" '{on=0; for (i = 1; i <= NF; i++) {
    if ($i == "DEPS" || $i == "LIBS" || $i == "SOURCES" || $i == "HEADER_ONLY") on = ($i == key)
    else if (on) printf "%s ", $i }}' <<<"$2"
}
while read -r module rest; do
  row=$(grep "^| \`$module\` | " <<<"$rows")
  uses_declared=$(echo $(words_after DEPS "$rest") $(words_after LIBS "$rest") | sed 's/ /, /g')
  uses_listed=$(awk -F' \\| ' '{print $4}' <<<"$row" | sed 's/ |$//')
  [ -n "$uses_declared" ] || uses_declared="—"
  [ "$uses_declared" = "$uses_listed" ] ||
    fail "module $module uses '$uses_declared' in src/CMakeLists.txt, $doc's table says '$uses_listed'"
  [ -d "include/bytewrist/$module" ] || fail "module $module has no include/bytewrist/$module/"
  for where in $(awk -F' \\| ' '{print $2}' <<<"$row" | grep -o '`[^`]*`' | tr -d '`'); do
    [ -e "$where" ] || fail "$doc's table puts module $module in $where, which does not exist"
  done
done <<<"$modules"
[ "$(ls -d include/bytewrist/*/ | xargs -n1 basename | sort)" = "$declared" ] ||
  fail "include/bytewrist/ holds folders that are no module: $(ls include/bytewrist)"

folders=$(git ls-files | grep / | cut -d/ -f1 | sort -u)
for folder in $folders; do
  grep -q "\`$folder/\|\`$folder\`\|\`$folder/[^\`]*\`" <<<"$layout" || fail "the Layout section does not name $folder/"
done
for named in $(grep -o '^| `[^`]*`' <<<"$layout" | sed 's/^| `//; s/`$//' | grep /); do
  [[ "$named" == *"<"* ]] || [ -e "$named" ] || fail "the Layout section names $named, which does not exist"
done
echo "$doc: $(wc -w <<<"$declared") modules with what they use, and $(wc -w <<<"$folders") top-level folders match the tree"
