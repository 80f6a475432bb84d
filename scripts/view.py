#!/usr/bin/python3
"""dronegame view DIR: writes DIR/view.html, a self-contained 3-D replay of a run directory.

The page inlines three.js (npm registry, viewer/package.json), viewer/viewer.js and the run's
data: positions per control instant (trajectories.csv), the planned trajectories (plans.csv, every
other horizon point), obstacles (obstacles.csv), the time series (timeseries.csv) and the summary
figures (summary.json, manifest.json). It opens from disk with no network access.

Exit codes: 0 written, 2 bad input (no such directory, not a run directory, a missing file),
3 the viewer's assets are not installed (scripts/install-deps.sh, then rebuild).
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, check_ends_whole, check_row_width, load_json, run_main  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))




def assets():
    """template.html, viewer.js and three.min.js: installed next to this script (the build's
    share/dronegame/viewer/) or in the source tree (viewer/, viewer/node_modules/)."""
    for base in (os.path.join(HERE, "viewer"), os.path.join(HERE, "..", "viewer")):
        template = os.path.join(base, "template.html")
        script = os.path.join(base, "viewer.js")
        three = next((p for p in (os.path.join(base, "three.min.js"),
                                  os.path.join(base, "node_modules", "three", "build", "three.min.js"))
                      if os.path.exists(p)), None)
        if os.path.exists(template) and os.path.exists(script) and three:
            return template, script, three
    print("dronegame view: error: three.js is not installed (scripts/install-deps.sh runs npm ci "
          "in viewer/; then rebuild)", file=sys.stderr)
    sys.exit(3)


def rows(path, required=True):
    """The rows of a CSV as dicts, one at a time (the largest files, trajectories.csv and
    plans.csv, are never held whole: 1000 drones' took over 1 GB as dicts); the file's whole last
    line checked first, each row's width as it comes."""
    if not os.path.exists(path):
        if required:
            raise BadInput(f"{path}: no such file")
        return
    check_ends_whole(path)
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                return
            for n, r in enumerate(reader, start=2):
                check_row_width(path, header, r, n)
                yield dict(zip(header, r))
    except (UnicodeDecodeError, csv.Error) as e:
        raise BadInput(f"{path}: not a readable CSV: damaged ({str(e)[:120]})")


def number(cell):
    return None if cell in ("", None) else float(cell)


def fmt(v, digits=4):
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        if isinstance(v, float) and not math.isfinite(v):
            return "n/a"
        if isinstance(v, int) or (v.is_integer() and abs(v) < 1e15 and abs(v) >= 1):
            # (a count or a whole time as it is: 12345, not 1.234e+04)
            return str(int(v))
        return f"{v:.{digits}g}"
    return str(v)


def main():
    if len(sys.argv) != 2:
        raise BadInput("usage: dronegame view DIR")
    d = sys.argv[1]
    if not os.path.isdir(d):
        raise BadInput(f"{d}: " + ("not a directory (a run or sweep directory is expected)" if os.path.exists(d)
                                   else "no such directory"))
    if not os.path.exists(os.path.join(d, "summary.json")):
        if os.path.exists(os.path.join(d, "table.csv")):
            raise BadInput(f"{d}: a sweep's directory: view one of its runs (DIR/runs/NNNN, kept with keep_runs: true)")
        raise BadInput(f"{d}: not a run directory (no summary.json)")
    template, script, three = assets()
    summary = load_json(os.path.join(d, "summary.json"))
    manifest = {}
    if os.path.exists(os.path.join(d, "manifest.json")):
        manifest = load_json(os.path.join(d, "manifest.json"))

    if not os.path.exists(os.path.join(d, "trajectories.csv")):
        raise BadInput(f"{d}/trajectories.csv: no such file (a sweep's runs keep it only with keep_runs: true)")
    # One instant at a time: its drones' rows (every instant has a row of every drone, the run
    # writes whole steps: one without would be drawn at the origin).
    times, frames, groups = [], [], {}
    for r in rows(os.path.join(d, "trajectories.csv")):
        t = float(r["time_s"])
        if not times or t != times[-1]:
            times.append(t)
            frames.append({})
        i = int(r["drone"])
        groups[i] = int(r["group"])
        frames[-1][i] = (round(float(r["x_m"]), 4), round(float(r["y_m"]), 4), round(float(r["z_m"]), 4))
    if not times:
        raise BadInput(f"{d}/trajectories.csv: no rows (the run stopped before its first step, or a sweep's run "
                       "without keep_runs: true)")
    n = 1 + max(groups)
    pos = []
    for t, frame in zip(times, frames):
        if len(frame) != n:
            raise BadInput(f"{d}/trajectories.csv: the instant t = {t:g} s has {len(frame)} rows of {n} drones: damaged")
        pos.append([c for i in range(n) for c in frame[i]])
    del frames
    groups = [groups.get(i, 0) for i in range(n)]

    plans = {}
    for r in rows(os.path.join(d, "plans.csv"), required=False):
        k = int(r["k"])
        t = float(r["time_s"])
        entry = plans.setdefault(t, [None] * n)
        i = int(r["drone"])
        if entry[i] is None:
            entry[i] = []
        entry[i].append((k, round(float(r["x_m"]), 4), round(float(r["y_m"]), 4), round(float(r["z_m"]), 4)))
    plan_list = []
    for t in sorted(plans):
        paths = []
        for p in plans[t]:
            if p is None:
                paths.append(None)
                continue
            last = p[-1][0]
            keep = [q for q in p if q[0] % 2 == 0 or q[0] == last]  # every other point, and the end
            paths.append([c for q in keep for c in q[1:]])
        plan_list.append({"t": t, "paths": paths})

    obstacles = []
    ground = False
    for r in rows(os.path.join(d, "obstacles.csv"), required=False):
        if r["kind"] == "ground":
            ground = True
        else:
            obstacles.append({"kind": r["kind"], "x": float(r["x_m"]), "y": float(r["y_m"]), "r": float(r["radius_m"])})

    series = {k: [] for k in ("time_s", "min_distance_m", "mean_speed_desired_mps", "lane_index")}
    for r in rows(os.path.join(d, "timeseries.csv")):
        for k in series:
            series[k].append(number(r[k]))

    sep = summary.get("separation", {})
    worst = sep.get("worst") or {}
    figures = [
        ("mode", summary.get("mode")),
        ("scenario", summary.get("scenario")),
        ("drones", summary.get("drones")),
        ("seed", summary.get("seed")),
        ("complete", summary.get("complete") if not summary.get("checkpoint")
         else f"no: the figures below are the last checkpoint's, at {fmt(summary.get('sim_time_s'))} s simulated"
              + (f" (the replay goes on to {fmt(times[-1])} s)" if times[-1] > (summary.get("sim_time_s") or 0) else "")),
        ("simulated [s]", summary.get("sim_time_s")),
        ("lost drones", len(summary.get("lost_drones") or [])),
        ("min distance [m]", summary.get("min_distance_m")),
        ("min distance between groups [m]", summary.get("min_distance_between_groups_m")),
        ("min distance to obstacles [m]", summary.get("min_obstacle_distance_m")),
        (f"loss-of-separation events (< {fmt(sep.get('threshold_m'))} m)", sep.get("events")),
        ("worst separation [m]", worst.get("min_distance_m")),
        ("obstacle events (inside, or below the clearance)", summary.get("obstacle_events", {}).get("events")),
        ("avg speed along desired [m/s]", summary.get("avg_speed_desired_mps")),
        ("passage speed [m/s]", summary.get("mean_passage_speed_mps")),
        ("mean delay [s]", summary.get("mean_delay_s")),
        ("throughput [drones/s]", summary.get("throughput_per_s")),
        ("lane index at crossings", summary.get("lane_index_at_crossings")),
        ("solver mean iterations", summary.get("solver", {}).get("mean_iterations")),
        ("unconverged steps", summary.get("solver", {}).get("unconverged_steps")),
        ("comm dropped share", summary.get("comm", {}).get("dropped_share")
         if summary.get("comm", {}).get("active") else "fault model off"),
        ("git commit", manifest.get("git_commit")),
    ]
    title = f"{summary.get('scenario', '?')}, {summary.get('drones', '?')} drones, seed {summary.get('seed', '?')}"
    data = {
        "title": title,
        "n": n,
        "groups": groups,
        "times": times,
        "pos": pos,
        "plans": plan_list,
        "obstacles": obstacles,
        "ground": ground,
        "series": series,
        "separation_m": sep.get("threshold_m", 0),
        "summary": [[k, fmt(v)] for k, v in figures],
    }
    three_text = open(three).read()
    version = "?"
    pkg = os.path.join(os.path.dirname(three), "..", "package.json")
    if os.path.exists(pkg):
        version = json.load(open(pkg)).get("version", "?")
    elif os.path.exists(os.path.join(os.path.dirname(three), "three.version")):
        version = open(os.path.join(os.path.dirname(three), "three.version")).read().strip()
    # "</" inside inlined text would end the <script> element early.
    data_text = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    html = open(template).read()
    for key, value in (("@@TITLE@@", title), ("@@THREE_VERSION@@", version)):
        html = html.replace(key, value)
    # The large parts last, so that no placeholder inside them is replaced.
    before, after = html.split("@@VIEWER@@")
    html = before + open(script).read().replace("</script", "<\\/script") + after
    before, after = html.split("@@DATA@@")
    html = before + data_text + after
    before, after = html.split("@@THREE@@")
    html = before + three_text.replace("</script", "<\\/script") + after
    out = os.path.join(d, "view.html")
    with open(out + ".tmp", "w") as f:
        f.write(html)
    os.replace(out + ".tmp", out)
    print(out)


if __name__ == "__main__":
    run_main("view", main)
