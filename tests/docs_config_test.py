"""Every config key `dronegame check` resolves is in the reference with the default the code has,
and the reference names no key the code does not have: docs/config.md's section tables (`## game`:
`| key | default | ...`) and docs/comm.md's `comm` table, against the defaults an empty config
resolves to. Run with /usr/bin/python3 (python3-yaml): docs_config_test.py DRONEGAME SOURCE_DIR"""
import math
import os
import re
import subprocess
import sys
import tempfile

import yaml

bin_, src = sys.argv[1], sys.argv[2]
with tempfile.TemporaryDirectory() as tmp:
    empty = os.path.join(tmp, "empty.yaml")
    open(empty, "w").write("{}\n")
    defaults = yaml.safe_load(subprocess.run([bin_, "check", empty], check=True, capture_output=True, text=True).stdout)

code = {}
for section, keys in defaults.items():
    for key, value in keys.items():
        code[f"{section}.{key}"] = value

documented = {}  # section.key -> (default as written, file:line)
for name in ("config.md", "comm.md"):
    path = os.path.join(src, "docs", name)
    section = None
    for number, line in enumerate(open(path), start=1):
        heading = re.match(r"^(#+) (.*?)\s*$", line)
        if heading:
            words = heading.group(2)
            keys_of = re.fullmatch(r"Keys \(`([a-z_]+)`\)", words)
            section = keys_of.group(1) if keys_of else words if words in defaults else None
            continue
        row = re.match(r"^\| ([a-z0-9_]+) \| ([^|]*) \|", line)
        if section and row and row.group(1) != "key":
            documented[f"{section}.{row.group(1)}"] = (row.group(2).strip(), f"docs/{name}:{number}")


def same(value, written):
    written = written.strip("`")
    if isinstance(value, bool):
        return written == ("true" if value else "false")
    if isinstance(value, (int, float)):
        if written in (".inf", "inf"):
            return math.isinf(value) and value > 0
        try:
            return float(written) == float(value)
        except ValueError:
            return False
    if value in (None, ""):
        return written in ('""', "''", "")
    try:  # (PyYAML reads 1e-06, without a dot, as a text)
        return float(written) == float(value)
    except ValueError:
        return written == str(value)


fail = []
# (a check that printed no keys would pass every comparison below)
if len(code) < 50:
    fail.append(f"dronegame check gave {len(code)} config keys, expected the ninety-odd of the reference")
for key in sorted(set(code) - set(documented)):
    fail.append(f"{key} (default {code[key]!r}) is in no reference table")
for key in sorted(set(documented) - set(code)):
    fail.append(f"{documented[key][1]}: {key} is no config key")
for key in sorted(set(code) & set(documented)):
    written, where = documented[key]
    if not same(code[key], written):
        fail.append(f"{where}: {key}'s default is written {written!r}, the code's is {code[key]!r}")
for f in fail:
    print("FAIL:", f)
if not fail:
    print(f"ok: {len(code)} config keys, each in the reference with the code's default")
sys.exit(1 if fail else 0)
