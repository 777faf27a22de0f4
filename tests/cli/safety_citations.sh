#!/usr/bin/env bash
# docs/SAFETY.md and the README's safety table cite the tests that prove each row: every cited test
# must exist. A system test `module::test_name` (`…` ends a prefix, `module::*` any) is a function
# of tests/system/test_<module>.py, each `[case]` of it (comma-separated) a quoted case there; a
# unit test `Suite.Test` (`Suite.*`) a TEST of tests/; a `tests/...` path a file. Fails listing
# every citation that resolves to nothing, and on a table that cites nothing.
set -euo pipefail
cd "${SRC:?}"
python3 - docs/SAFETY.md README.md <<'PY'
import glob, re, sys

units = set()
for path in glob.glob("tests/**/*.cpp", recursive=True):
    with open(path) as f:
        units.update(re.findall(r"\bTEST(?:_F|_P)?\(\s*(\w+),\s*(\w+)\s*\)", f.read()))
suites = {suite for suite, _ in units}


def system_test(module, name, cases):
    try:
        with open("tests/system/test_%s.py" % module) as f:
            text = f.read()
    except FileNotFoundError:
        return "no tests/system/test_%s.py" % module
    functions = re.findall(r"^def (test_\w+)", text, re.M)
    if name == "*":
        found = functions
    elif name.endswith("…"):
        found = [f for f in functions if f.startswith(name[:-1])]
    else:
        found = [f for f in functions if f == name]
    if not found:
        return "no test %s in tests/system/test_%s.py" % (name, module)
    if cases and cases != "every case" and '"%s"' % cases not in text:
        missing = [c for c in cases.split(", ") if '"%s"' % c not in text]
        if missing:
            return "no case %s in tests/system/test_%s.py" % (", ".join(missing), module)
    return None


problems, cited = [], 0
for doc in sys.argv[1:]:
    with open(doc) as f:
        text = f.read()
    if doc == "README.md":  # its safety table only
        text = text[text.index("## Safety behaviour"):]
        text = text[:text.index("\n## ", 1)]
    for token in re.findall(r"`([^`]+)`", text):
        if token == "Suite.Test":  # the notation, explained
            continue
        m = re.fullmatch(r"([a-z_]+)::(test_[\w…]*|\*)(?:\[(.*)\])?", token)
        if m:
            cited += 1
            why = system_test(*m.groups())
            if why:
                problems.append("%s: `%s`: %s" % (doc, token, why))
            continue
        m = re.fullmatch(r"([A-Z]\w+)\.([A-Z]\w*|\*)", token)
        if m:
            cited += 1
            suite, name = m.groups()
            if (name == "*" and suite not in suites) or (name != "*" and (suite, name) not in units):
                problems.append("%s: `%s`: no such unit test" % (doc, token))
            continue
        m = re.fullmatch(r"(tests/[\w/.-]+)", token)
        if m:
            cited += 1
            if not glob.glob(m.group(1)):
                problems.append("%s: `%s`: no such file" % (doc, token))
for p in problems:
    print("FAIL: " + p, file=sys.stderr)
if cited < 40:
    print("FAIL: only %d citations found: the pattern no longer matches the docs" % cited,
          file=sys.stderr)
    sys.exit(1)
if problems:
    sys.exit(1)
print("safety_citations: all %d cited tests exist" % cited)
PY
