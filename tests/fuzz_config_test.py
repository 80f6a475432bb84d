"""Config and --set fuzzer: seeded mutations of the shipped configs (byte flips, truncation,
duplicated and deleted lines, wrong types, extreme numbers, deep nesting, huge strings, binary
junk) and random --set values, each checked with `dronegame check` (the strict loader and the
scenario generator): every case must exit 0 (valid) or 2 (invalid) within a few seconds, with a
message on exit 2 and never a crash, a signal, an internal error or a hang.
  /usr/bin/python3 fuzz_config_test.py DRONEGAME SOURCE_DIR [CASES] [SEED]"""
import glob
import os
import random
import subprocess
import sys
import tempfile

binary, src = sys.argv[1], sys.argv[2]
cases = int(sys.argv[3]) if len(sys.argv) > 3 else 400
seed = int(sys.argv[4]) if len(sys.argv) > 4 else 20261216
rng = random.Random(seed)
configs = sorted(glob.glob(os.path.join(src, "configs", "*.yaml")))
texts = [open(p, "rb").read() for p in configs]
keys = subprocess.run([binary, "check", configs[0]], capture_output=True, text=True).stdout
known = []
section = None
for line in keys.splitlines():
    if line and not line.startswith(" ") and line.endswith(":"):
        section = line[:-1]
    elif line.startswith("  ") and section:
        known.append(section + "." + line.strip().split(":")[0])
assert len(known) > 50, "could not list the config keys"
EXTREMES = ["0", "-0", "-1", "1e308", "-1e308", "1e-308", "5e-324", ".inf", "-.inf", ".nan", "NaN",
            "2147483648", "-2147483649", "9223372036854775808", "1e400", "0x10", "1_000", "true",
            "null", "~", "[]", "{}", "[1, 2]", "{a: 1}", "''", "'x'", "\"\\u0000\"", "a" * 5000,
            "!!binary AAAA", "&a 1", "*a", "|\n  x", "1.5", "100000", "3"]


def mutate(text):
    lines = text.split(b"\n")
    how = rng.randrange(10)
    if how == 0:  # byte flips
        b = bytearray(text)
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        return bytes(b)
    if how == 1:  # truncation
        return text[: rng.randrange(len(text))]
    if how == 2:  # a duplicated line
        i = rng.randrange(len(lines))
        return b"\n".join(lines[: i + 1] + [lines[i]] + lines[i + 1:])
    if how == 3:  # a deleted line
        i = rng.randrange(len(lines))
        return b"\n".join(lines[:i] + lines[i + 1:])
    if how == 4:  # a value replaced by an extreme or a wrong type
        i = rng.randrange(len(lines))
        if b":" in lines[i]:
            k = lines[i].split(b":")[0]
            lines[i] = k + b": " + rng.choice(EXTREMES).encode()
        return b"\n".join(lines)
    if how == 5:  # deep nesting
        d = rng.randint(10, 3000)
        return text + b"\nsolver:\n  x: " + b"[" * d + b"]" * d + b"\n"
    if how == 6:  # a huge string
        return text + b"\nscenario:\n  name: " + b"z" * rng.randint(1000, 2000000) + b"\n"
    if how == 7:  # binary junk
        return bytes(rng.randrange(256) for _ in range(rng.randint(1, 3000)))
    if how == 8:  # a second document, anchors, tabs
        return text + rng.choice([b"\n---\nsim: {duration_s: 1}\n", b"\na: &x [*x]\n", b"\n\tgame: 1\n"])
    return text  # unchanged: must be valid


def run(args, stdin_path=None):
    try:
        p = subprocess.run([binary] + args, capture_output=True, timeout=10)
    except subprocess.TimeoutExpired:
        return None, b""
    return p.returncode, p.stdout + p.stderr


failures = []
with tempfile.TemporaryDirectory() as tmp:
    for c in range(cases):
        base = rng.randrange(len(texts))
        path = os.path.join(tmp, f"case{c}.yaml")
        sets = []
        if rng.random() < 0.4:
            text = texts[base]
            for _ in range(rng.randint(1, 3)):
                sets += ["--set", rng.choice(known) + "=" + rng.choice(EXTREMES)]
        else:
            text = mutate(texts[base])
        with open(path, "wb") as f:
            f.write(text)
        rc, out = run(["check", path] + sets)
        ok = rc in (0, 2) and b"internal error" not in out and b"Traceback" not in out
        if rc == 2 and not out.strip():
            ok = False  # exit 2 must say why
        if rc == 2 and len(out) > 20000:
            ok = False  # messages cut their values
        if not ok:
            keep = os.path.join(tempfile.gettempdir(), f"fuzz_config_failure_{seed}_{c}.yaml")
            with open(keep, "wb") as f:
                f.write(text)
            failures.append(f"case {c} (from {os.path.basename(configs[base])}, {' '.join(sets)[:200]}): "
                            f"exit {rc}: {out[-300:]!r}; kept as {keep}")
print(f"{cases} cases, seed {seed}: {len(failures)} failures")
for f in failures[:20]:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
