#!/usr/bin/env bash
# The README and docs/ stand on their own: every relative link names a file of the repository and,
# with #anchor, a heading of that file (GitHub's anchors); none points outside the repository
# (../shared, /work/shared) or names an issue number.
set -euo pipefail
cd "${SRC:?}"
python3 - README.md docs/*.md <<'PY'
import os, re, sys

def anchors(path):
    slugs, seen = set(), {}
    in_code = False
    for line in open(path, encoding="utf-8"):
        if line.startswith("```"):
            in_code = not in_code
        if in_code or not re.match(r"#{1,6} ", line):
            continue
        title = line.lstrip("#").strip().lower()
        slug = re.sub(r"[^\w\- ]", "", title.replace("`", "")).replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        slugs.add(slug if n == 0 else "%s-%d" % (slug, n))
    return slugs

problems, links = [], 0
for doc in sys.argv[1:]:
    text = open(doc, encoding="utf-8").read()
    for number, line in enumerate(text.splitlines(), 1):
        where = "%s:%d" % (doc, number)
        if re.search(r"\.\./shared|/work/shared|\bissues? #?\d+|(^|[\s(])#\d+\b", line, re.I):
            problems.append("%s points outside the repository or names an issue: %s" % (where, line.strip()))
        for target in re.findall(r"\]\(([^)\s]+)\)", line):
            if re.match(r"[a-z]+:", target):
                continue  # a URL
            links += 1
            path, _, anchor = target.partition("#")
            file = os.path.normpath(os.path.join(os.path.dirname(doc), path)) if path else doc
            if not os.path.exists(file):
                problems.append("%s links %s, which does not exist" % (where, target))
            elif anchor and file.endswith(".md") and anchor not in anchors(file):
                problems.append("%s links %s: %s has no heading #%s" % (where, target, file, anchor))
if problems:
    sys.exit("docs_links: FAIL:\n" + "\n".join(problems))
print("docs: %d relative links in %d files, each to a file and heading of the repository"
      % (links, len(sys.argv) - 1))
PY
