#!/usr/bin/env python3
"""Every relative link of the README and docs/*.md names a file that exists (a link is resolved
from the directory of the file it is in, as a Markdown viewer resolves it), and every #anchor
into a Markdown file names one of its headings (GitHub's anchors: lower case, punctuation but
'-' and '_' dropped, spaces as '-').
  docs_links_test.py SOURCE_DIR"""
import glob
import os
import re
import sys

src = sys.argv[1]
files = [os.path.join(src, "README.md")] + sorted(glob.glob(os.path.join(src, "docs", "*.md")))


def anchors(path):
    out = set()
    fenced = False
    for line in open(path, encoding="utf-8"):
        if line.startswith("```"):
            fenced = not fenced  # (a `#` line in a code block is no heading)
            continue
        m = None if fenced else re.match(r"#+\s+(.*)", line)
        if m:
            a = re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-")
            out.add(a)
    return out


bad = []
links = 0
for f in files:
    text = open(f, encoding="utf-8").read()
    # (code spans and blocks hold no links)
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    text = re.sub(r"`[^`\n]*`", "", text)
    for m in re.finditer(r"\]\(([^)\s]+)\)", text):
        target = m.group(1)
        if re.match(r"[a-z]+:", target):
            continue
        links += 1
        path, _, anchor = target.partition("#")
        full = os.path.normpath(os.path.join(os.path.dirname(f), path)) if path else f
        rel = os.path.relpath(f, src)
        if not os.path.exists(full):
            bad.append(f"{rel}: link to {target}: no such file")
        elif anchor and full.endswith(".md") and anchor not in anchors(full):
            bad.append(f"{rel}: link to {target}: no heading '{anchor}' in {os.path.relpath(full, src)}")
for b in bad:
    print("FAIL:", b)
print(f"{links} relative links in {len(files)} files, {len(bad)} broken")
sys.exit(1 if bad else 0)
