#!/usr/bin/python3
"""dronegame view DIR: writes DIR/view.html, a self-contained 3-D replay of a run directory.

The page inlines three.js (npm registry, viewer/package.json), viewer/viewer.js and the run's
data: positions per control instant (trajectories.csv), the planned trajectories (plans.csv, every
other horizon point), obstacles (obstacles.csv), the time series (timeseries.csv), the losses of
separation and obstacle events (events.csv, obstacle_events.csv), the drones lost and the summary
figures (summary.json, manifest.json, config.yaml). It opens from disk with no network access.

Exit codes: 0 written, 2 bad input (no such directory, not a run directory, a missing file),
3 the viewer's assets are not installed (scripts/install-deps.sh, then rebuild).
"""
import html as htmltext
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, csv_records, load_json, load_summary, run_main  # noqa: E402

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


def numbered(path, required=True):
    """The rows of a CSV as dicts, one at a time, each with its place (path:line) for error
    messages (the largest files, trajectories.csv and plans.csv, are never held whole: 1000
    drones' took over 1 GB as dicts); csv_records' checks: the file's whole last line first,
    each row's width as it comes."""
    if not os.path.exists(path):
        if required:
            raise BadInput(f"{path}: no such file")
        return
    records = csv_records(path)
    header = next(records)
    for n, r in records:
        yield f"{path}:{n}", dict(zip(header, r))


def number(cell, where=""):
    """A CSV cell's number (None for an empty cell); a cell that is no finite number is bad input,
    named by `where` (file and line)."""
    if cell in ("", None):
        return None
    try:
        v = float(cell)
    except ValueError:
        raise BadInput(f"{where}: {cell[:40]!r} is no number: damaged")
    if not math.isfinite(v):
        raise BadInput(f"{where}: {cell[:40]!r} is not finite: damaged")
    return v


def present(cell, where, what):
    """number() of a cell that may not be empty."""
    v = number(cell, where)
    if v is None:
        raise BadInput(f"{where}: no {what}: damaged")
    return v


def whole(cell, where, what):
    """A whole number of [0, 10^6) (a group, a horizon index), else bad input."""
    v = number(cell, where)
    if v is None or v != int(v) or not 0 <= v < 1e6:
        raise BadInput(f"{where}: {what} {cell[:40]!r} is no whole number of [0, 10^6): damaged")
    return int(v)


def drone_id(cell, n, where):
    """A drone id of [0, n)."""
    try:
        i = int(cell)
    except ValueError:
        raise BadInput(f"{where}: drone {cell[:40]!r} is no drone id: damaged")
    if not 0 <= i < n:
        raise BadInput(f"{where}: drone {i} is not one of the run's {n}: damaged")
    return i


def planned_duration(d):
    """sim.duration_s of the run's config.yaml (None where it cannot be read)."""
    try:
        import yaml
        with open(os.path.join(d, "config.yaml")) as f:
            v = (yaml.safe_load(f) or {}).get("sim", {}).get("duration_s")
        return float(v) if v is not None else None
    except Exception:  # (a figure for the title only: the config is the run's own business)
        return None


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
    args = sys.argv[1:]
    every = None
    if len(args) == 3 and args[1] == "--every":
        try:
            every = float(args[2])
        except ValueError:
            every = None
        if every is None or not math.isfinite(every) or every < 1e-6:
            raise BadInput(f"--every: expected a number of simulated seconds of at least 1e-6 (game.step_s's "
                           f"least), got '{args[2]}'")
        args = args[:1]
    if len(args) != 1:
        raise BadInput("usage: dronegame view DIR [--every S]")
    d = args[0]
    if not os.path.isdir(d):
        raise BadInput(f"{d}: " + ("not a directory (a run or sweep directory is expected)" if os.path.exists(d)
                                   else "no such directory"))
    if not os.path.exists(os.path.join(d, "summary.json")):
        if os.path.exists(os.path.join(d, "table.csv")):
            raise BadInput(f"{d}: a sweep's directory: view one of its runs (DIR/runs/NNNN, kept with keep_runs: true)")
        raise BadInput(f"{d}: not a run directory (no summary.json)")
    template, script, three = assets()
    summary = load_summary(os.path.join(d, "summary.json"))
    manifest = {}
    if os.path.exists(os.path.join(d, "manifest.json")):
        manifest = load_json(os.path.join(d, "manifest.json"))

    if not os.path.exists(os.path.join(d, "trajectories.csv")):
        raise BadInput(f"{d}/trajectories.csv: no such file (a sweep's runs keep it only with keep_runs: true)")
    # One instant at a time: its drones' rows (every instant has a row of every drone, the run
    # writes whole steps: one without would be drawn at the origin).
    times, frames, groups = [], [], {}
    file_times = []  # (the file's first two instants: its spacing, for --every)

    def kept(t):  # (--every: the instants at whole multiples of it, to rounding)
        return every is None or abs(t / every - round(t / every)) <= 1e-6

    for where, r in numbered(os.path.join(d, "trajectories.csv")):
        t = number(r["time_s"], where)
        if len(file_times) < 2 and (not file_times or t != file_times[-1]):
            file_times.append(t)
        if not kept(t):
            groups.setdefault(drone_id(r["drone"], 1 << 30, where), whole(r["group"], where, "group"))
            continue
        if not times or t != times[-1]:
            times.append(t)
            frames.append({})
        i = drone_id(r["drone"], 1 << 30, where)
        groups[i] = whole(r["group"], where, "group")
        frames[-1][i] = tuple(round(present(r[c], where, c), 4) for c in ("x_m", "y_m", "z_m"))
    if every is not None and len(file_times) == 2:
        spacing = file_times[1] - file_times[0]
        if len(times) < 2 or abs(every / spacing - round(every / spacing)) > 1e-6:
            # (t = 0 is always kept: an S beyond the run, or not a multiple of the file's spacing,
            # keeps fewer or other instants than asked)
            print(f"dronegame view: warning: --every {every:g} s: the file's instants are {spacing:g} s apart, "
                  f"so {len(times)} instant(s) are whole multiples of it and kept", file=sys.stderr)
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

    # The plans, reduced instant by instant as the file goes (it is written in time order): every
    # other horizon point and the end of each. An instant's points are held only until the next.
    plans = {}
    plan_points = 0

    def reduce_plans(t, entry):
        paths = []
        for p in entry:
            if p is None:
                paths.append(None)
                continue
            last = p[-1][0]
            keep = [q for q in p if q[0] % 2 == 0 or q[0] == last]  # every other point, and the end
            paths.append([c for q in keep for c in q[1:]])
        plans[t] = paths

    current_t, entry = None, None
    for where, r in numbered(os.path.join(d, "plans.csv"), required=False):
        t = number(r["time_s"], where)
        if not kept(t):
            continue
        if t != current_t:
            if entry is not None:
                reduce_plans(current_t, entry)
            current_t = t
            entry = [None] * n
            if t in plans:
                raise BadInput(f"{where}: the plans of t = {t:g} s come again after another instant's: damaged")
        i = drone_id(r["drone"], n, where)
        if entry[i] is None:
            entry[i] = []
        entry[i].append((whole(r["k"], where, "k"),) + tuple(round(present(r[c], where, c), 4) for c in ("x_m", "y_m", "z_m")))
        plan_points += 1
    if entry is not None:
        reduce_plans(current_t, entry)
    plan_list = [{"t": t, "paths": plans[t]} for t in sorted(plans)]
    del plans

    obstacles = []
    ground = False
    for where, r in numbered(os.path.join(d, "obstacles.csv")):
        if r["kind"] == "ground":
            ground = True
        elif r["kind"] == "cylinder":
            # (a cylinder's cells may not be empty: one of no radius was drawn at the origin)
            obstacles.append({"kind": "cylinder", "x": present(r["x_m"], where, "x_m"), "y": present(r["y_m"], where, "y_m"),
                              "r": present(r["radius_m"], where, "radius_m")})
        else:
            raise BadInput(f"{where}: obstacle kind {r['kind'][:40]!r} (ground or cylinder): damaged")

    series = {k: [] for k in ("time_s", "min_distance_m", "mean_speed_desired_mps", "lane_index")}
    for where, r in numbered(os.path.join(d, "timeseries.csv")):
        for k in series:
            series[k].append(number(r[k], where))

    # Losses of separation and obstacle events: who, when, how close (the page marks and lists
    # them; events.csv is written as events end, the open ones last).
    events = []
    for where, r in numbered(os.path.join(d, "events.csv")):
        events.append({"a": drone_id(r["drone_a"], n, where), "b": drone_id(r["drone_b"], n, where),
                       "start": number(r["start_s"], where), "end": number(r["end_s"], where),
                       "min": number(r["min_distance_m"], where), "at": number(r["min_time_s"], where),
                       "open": r.get("open") == "1"})
    obstacle_events = []
    for where, r in numbered(os.path.join(d, "obstacle_events.csv")):
        obstacle_events.append({"drone": drone_id(r["drone"], n, where), "obstacle": r["obstacle"],
                                "start": number(r["start_s"], where), "end": number(r["end_s"], where),
                                "min": number(r["min_distance_m"], where), "at": number(r["min_time_s"], where)})
    for e in events + obstacle_events:
        if e["at"] is None:
            e["at"] = e["start"]
    events.sort(key=lambda e: (e["at"], e.get("a", 0)))
    obstacle_events.sort(key=lambda e: (e["at"], e["drone"]))
    lost = [{"drone": drone_id(str(x.get("drone")), n, f"{d}/summary.json lost_drones"),
             "t": present(str(x.get("time_s") or 0.0), f"{d}/summary.json lost_drones", "time_s"),
             "reason": str(x.get("reason", ""))}
            for x in (summary.get("lost_drones") or [])]

    sep = summary.get("separation", {})
    worst = sep.get("worst") or {}
    solver = summary.get("solver", {})
    algorithm = solver.get("algorithm") or "game"
    reactive = algorithm not in ("game",)  # (no solver: the reactive planners and constant_velocity)
    planner = algorithm + (f", {solver.get('method')}" if algorithm == "game" and solver.get("method") else "")
    duration = planned_duration(d)
    complete = summary.get("complete")
    of = f" of {fmt(duration)} s" if duration is not None else ""
    if summary.get("checkpoint"):
        complete_text = (f"no: the figures below are the last checkpoint's, at {fmt(summary.get('sim_time_s'))} s "
                         f"simulated{of}"
                         + (f" (the replay goes on to {fmt(times[-1])} s)" if times[-1] > (summary.get("sim_time_s") or 0) else ""))
    elif complete is False:
        complete_text = f"no: stopped at {fmt(summary.get('sim_time_s'))} s simulated{of}"
    else:
        complete_text = complete
    na = "n/a (reactive planner)" if algorithm in ("orca", "social_force") else "n/a (no solver)"
    # (the clipped count is a reactive planner's figure: the game handles its bound exactly)
    clipped = solver.get("clipped_drone_steps") if reactive else "n/a (the game's bound is exact)"
    lost_text = len(lost)
    if lost:
        lost_text = f"{len(lost)}: " + "; ".join(f"drone {x['drone']} at {fmt(x['t'])} s ({x['reason']})" for x in lost[:5]) \
            + (f"; {len(lost) - 5} more" if len(lost) > 5 else "")
    threshold = sep.get("threshold_m")
    figures = [
        ("mode", summary.get("mode")),
        ("scenario", summary.get("scenario")),
        ("planner", planner),
        ("drones", summary.get("drones")),
        ("seed", summary.get("seed")),
        ("complete", complete_text),
        ("simulated [s]", summary.get("sim_time_s")),
        # (trajectories.csv has a row per control instant that starts a period: the state the
        # last period leads to is not among them)
        ("replay [s]", f"{fmt(times[0])} to {fmt(times[-1])}, the control instants"),
        ("lost drones", lost_text),
        ("min distance [m]", summary.get("min_distance_m")),
        ("min distance between groups [m]", summary.get("min_distance_between_groups_m")),
        ("min distance to obstacles [m]", summary.get("min_obstacle_distance_m")),
        (f"loss-of-separation events (< {fmt(threshold)} m)" if threshold else "loss-of-separation events",
         sep.get("events") if threshold else "off (monitor.separation_m: 0)"),
        ("worst separation [m]", worst.get("min_distance_m")),
        ("obstacle events (inside, or below the clearance)", summary.get("obstacle_events", {}).get("events")),
        ("avg speed along desired [m/s]", summary.get("avg_speed_desired_mps")),
        ("passage speed [m/s]", summary.get("mean_passage_speed_mps")),
        ("mean delay [s]", summary.get("mean_delay_s")),
        ("throughput [drones/s]", summary.get("throughput_per_s")),
        ("lane index at crossings", summary.get("lane_index_at_crossings")),
        ("solver mean iterations", na if reactive else solver.get("mean_iterations")),
        ("max Nash gap", na if reactive else solver.get("max_nash_gap")),
        (f"steps with a Nash gap above tolerance ({fmt(solver.get('tolerance'))})", na if reactive else solver.get("gap_unconverged_steps")),
        ("steps at the iteration cap (the solver's own count)", na if reactive else solver.get("unconverged_steps")),
        ("diverged / fallback steps", na if reactive else f"{fmt(solver.get('diverged_steps'))} / {fmt(solver.get('fallback_steps'))}"),
        ("drone-steps with the acceleration clipped", clipped),
        ("comm dropped share", summary.get("comm", {}).get("dropped_share")
         if summary.get("comm", {}).get("active") else "fault model off"),
        ("git commit", manifest.get("git_commit")),
    ]
    title = (("INCOMPLETE: " if complete is False or summary.get("checkpoint") else "")
             + f"{summary.get('scenario', '?')}, {summary.get('drones', '?')} drones, {planner}, seed {summary.get('seed', '?')}")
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
        "events": events,
        "obstacle_events": obstacle_events,
        "lost": lost,
        # (escaped: the page puts them in as HTML; a reason or a name is the run's text)
        "summary": [[htmltext.escape(k), htmltext.escape(fmt(v))] for k, v in figures],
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
    for key, value in (("@@TITLE@@", htmltext.escape(title)), ("@@THREE_VERSION@@", htmltext.escape(version))):
        html = html.replace(key, value)
    # The large parts last, so that no placeholder inside them is replaced.
    before, after = html.split("@@VIEWER@@")
    html = before + open(script).read().replace("</script", "<\\/script") + after
    before, after = html.split("@@DATA@@")
    html = before + data_text + after
    before, after = html.split("@@THREE@@")
    html = before + three_text.replace("</script", "<\\/script") + after
    out = os.path.join(d, "view.html")
    try:
        with open(out + ".tmp", "w") as f:
            f.write(html)
        os.replace(out + ".tmp", out)
    except OSError as e:
        try:
            os.remove(out + ".tmp")
        except OSError:
            pass
        raise BadInput(f"{out}: cannot be written: {e.strerror}")
    # (the page's size says what a large run costs; plans.csv thinned to every other point)
    print(f"{out} ({len(html) / 1e6:.1f} MB: {len(times)} instants of {n} drones, {len(plan_list)} plan "
          f"instants from {plan_points} plan points)")


if __name__ == "__main__":
    run_main("view", main)
