#!/usr/bin/python3
"""Checks a run directory's files parse (docs/outputs.md): every CSV has its header and rows of
exactly the header's width whose cells are numbers, empty (not applicable) or the documented words;
summary.json and manifest.json are valid JSON, no key twice in an object. Prints one line per file; exits 1 on the first fault.

usage: check_run_dir.py DIR [--expect-incomplete]
"""
import csv
import json
import math
import os
import re
import sys

WORDS = {"termination": {"converged", "max_iterations", "diverged"}, "plane": {"x=0", "y=0"},
         "kind": {"ground", "cylinder"}}


def check_csv(path):
    with open(path, newline="") as f:
        text = f.read()
    if not text.endswith("\n"):
        raise ValueError("does not end with a whole line")
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise ValueError("no header")
    header = rows[0]
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"line {n}: {len(row)} cells, header has {len(header)}")
        for name, cell in zip(header, row):
            if cell == "" or cell in WORDS.get(name, ()):
                continue
            if name == "obstacle" and (cell == "ground" or re.fullmatch(r"cylinder \d+", cell)):
                continue
            value = float(cell)
            if math.isnan(value):
                raise ValueError(f"line {n}: {name} is NaN (non-applicable cells are empty)")
    return len(rows) - 1


def unique_keys(pairs):
    """A JSON object whose keys are unique (a key twice: most readers keep the last silently)."""
    keys = [k for k, _ in pairs]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ValueError(f"a key given twice in one object: {', '.join(twice)}")
    return dict(pairs)


COMM_COUNTS = ("sent", "delivered", "dropped", "out_of_range", "delayed", "silenced", "uses_live", "uses_shifted",
               "uses_constant_velocity")


def check_comm(d, summary):
    """summary.json's comm counts are comm.csv's column sums: the summary counts the steps the
    run recorded (an interrupted distributed run had counted one period more)."""
    path = os.path.join(d, "comm.csv")
    if not os.path.exists(path) or not summary.get("comm", {}).get("active"):
        return
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if summary.get("checkpoint"):
        # (a checkpoint's counts are of its steps; comm.csv went on after it)
        rows = [r for r in rows if int(r["step"]) < summary["steps"]]
    for key in COMM_COUNTS:
        total = sum(int(r[key]) for r in rows)
        if summary["comm"][key] != total:
            raise ValueError(f"summary.json comm.{key} is {summary['comm'][key]}, comm.csv's {len(rows)} rows sum to {total}")
    print(f"comm: summary counts = comm.csv sums over {len(rows)} steps")


def main():
    d = sys.argv[1]
    expect_incomplete = "--expect-incomplete" in sys.argv
    for name in sorted(os.listdir(d)):
        p = os.path.join(d, name)
        if name == "row.csv":
            # (a sweep's run: its line of table.csv under the table's header, swept text quoted
            # with \" as the sweep writes it)
            with open(p, newline="") as f:
                lines = list(csv.reader(f, escapechar="\\", doublequote=False))
            if len(lines) != 2 or len(lines[0]) != len(lines[1]):
                raise ValueError(f"{name}: not a header and one row of its width")
            print(f"{name}: 1 row")
        elif name.endswith(".csv"):
            print(f"{name}: {check_csv(p)} rows")
    summary = json.load(open(os.path.join(d, "summary.json")), object_pairs_hook=unique_keys)
    json.load(open(os.path.join(d, "manifest.json")), object_pairs_hook=unique_keys)
    check_comm(d, summary)
    if expect_incomplete and (summary["complete"] or not summary["checkpoint"]):
        raise SystemExit("FAIL: summary.json not marked incomplete (complete false, checkpoint true)")
    print(f"summary.json: complete={summary['complete']} checkpoint={summary['checkpoint']} "
          f"sim_time_s={summary['sim_time_s']}")


if __name__ == "__main__":
    try:
        main()
    except (ValueError, KeyError, json.JSONDecodeError, OSError) as e:
        print(f"FAIL: {e}")
        sys.exit(1)
