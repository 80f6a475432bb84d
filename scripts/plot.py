#!/usr/bin/python3
"""dronegame plot DIR: PNG figures of a run directory or a sweep directory into DIR/plots/.

Run by `dronegame plot` under Debian's /usr/bin/python3 with python3-matplotlib (headless: Agg).
The files read are documented in docs/outputs.md.

  run directory (summary.json, timeseries.csv, ...):
    snapshots_xy.png, snapshots_xz.png  positions and each drone's planned trajectory at chosen
                                        times (--times, default four plan instants over the run)
    crossings.png                       crossing points at the reference plane by group (lanes)
    min_distance.png                    minimum distance over time (pairs, between groups,
                                        obstacles) with the separation threshold
    speed.png                           mean, minimum and along-desired speed over time
    lanes.png                           lane index of the recent crossings over time
    flow.png                            density and flow per window at the plane; flow against density
    delay.png                           travel-time delay against free flight per drone
    solver.png                          iterations, Nash gap against solver.tolerance, residual, drones above tolerance per period
                                        (a reactive planner: the largest acceleration asked for, the drones clipped)
    comm.png                            (with comm.csv) drops and prediction age per period
  sweep directory (table.csv, runs/NNNN/):
    sweep_<key>.png                     each figure of merit against the swept key: mean over
                                        seeds with the min-max spread
    fundamental_diagram.png             flow against density over every run's occupied windows

Exit codes: 0 done, 2 bad input (no such directory, nothing to plot, missing file, bad --times).
"""
import argparse
import math
import os
import shutil
import signal
import sys
import tempfile
import warnings

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import (BadInput, check_ends_whole, check_numbers, csv_records, first_copies, load_json,  # noqa: E402
                       load_summary, run_main)

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
DPI = 110




def read_csv(path, required=True, backslash_escapes=False, text=None):
    """Columns of a CSV as float arrays (empty cells NaN) and, for text columns, lists. `text`:
    the columns that may hold text, any other cell that is no number is BadInput (a damaged
    file); None: any column may (a sweep's table, whose swept values may be text)."""
    if not os.path.exists(path):
        if required:
            raise BadInput(f"{path}: no such file")
        return None
    records = csv_records(path, backslash_escapes)
    header = next(records)
    numbered = list(records)
    if text is not None:
        check_numbers(path, header, numbered, [c for c in header if c not in text])
    rows = [r for _, r in numbered]
    # (a sweep's table: its case and swept columns may hold any text, "inf" a case's name)
    swept = set(header[:header.index("seed")]) if text is None and "seed" in header else set()
    cols = {}
    for i, name in enumerate(header):
        cells = [r[i] for r in rows]  # (every row the header's width: csv_records)
        try:
            cols[name] = np.array([float(c) if c != "" else math.nan for c in cells])
        except ValueError:
            cols[name] = cells
            continue
        # (a column of numbers holds no NaN or inf: dronegame writes an empty cell for a value
        # that is not applicable, docs/outputs.md; check_numbers looked already where `text` is
        # given)
        if text is None and name not in swept:
            written = np.array([c != "" for c in cells], dtype=bool)
            bad = written & ~np.isfinite(cols[name])
            if bad.any():
                n, c = next((n, c) for ((n, _), c, b) in zip(numbered, cells, bad) if b)
                raise BadInput(f"{path}: line {n}: {name} is {c[:40]!r}, not a finite number: damaged")
    cols["_rows"] = len(rows)
    return cols


def load_numeric(path, columns):
    """A large numeric CSV (trajectories, plans) as a 2-D array of the named columns."""
    if not os.path.exists(path):
        return None
    try:
        with open(path) as f:
            header = f.readline().strip().split(",")
        missing = [c for c in columns if c not in header]
        if missing:
            raise BadInput(f"{path}: no column {', '.join(missing)} (not a dronegame file, or damaged)")
        idx = [header.index(c) for c in columns]
        check_ends_whole(path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # (a file of its header only: no rows, said by the caller)
            a = np.loadtxt(path, delimiter=",", skiprows=1, usecols=idx, ndmin=2)
    except (ValueError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: damaged or truncated ({str(e).splitlines()[0][:120]})")
    # (dronegame writes no NaN or inf: docs/outputs.md)
    bad = np.argwhere(~np.isfinite(a))
    if len(bad):
        row, col = bad[0]
        raise BadInput(f"{path}: line {row + 2}: {columns[col]} is {a[row, col]!r}, not a finite number: damaged")
    return a



# Which run a figure is of, written under every figure of a run (plot_run sets it): two runs of
# one scenario, one with faults, otherwise have the same titles.
RUN_LABEL = None


def save(fig, out, name, made):
    path = os.path.join(out, name)  # (out: a temporary directory, main() moves the figures into DIR/plots/)
    if RUN_LABEL:
        fig.text(0.01, 0.0, RUN_LABEL, fontsize=7, color="0.35", ha="left", va="top")
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    made.append(path)


def legend(ax, **kw):
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def group_colour(g):
    return COLOURS[int(g) % len(COLOURS)]


def draw_obstacles(ax, obstacles, plane):
    first = True
    for kind, x, y, r in zip(obstacles["kind"], obstacles["x_m"], obstacles["y_m"], obstacles["radius_m"]):
        if kind == "cylinder":
            if plane == "xy":
                ax.add_patch(plt.Circle((x, y), r, color="0.75", zorder=0, label="obstacles" if first else None))
            else:
                # A vertical cylinder seen from the side spans every height: hatched and light, so
                # that drones passing beside it (the gap is along y) are not read as inside it.
                ax.axvspan(x - r, x + r, facecolor="0.93", edgecolor="0.7", hatch="//", lw=0, zorder=0,
                           label="obstacles (side view: beside them in y)" if first else None)
            first = False
        elif kind == "ground" and plane == "xz":
            ax.axhline(0.0, color="0.4", lw=1.0)


def snapshots(d, out, summary, times, made):
    traj = load_numeric(os.path.join(d, "trajectories.csv"), ["time_s", "drone", "group", "x_m", "y_m", "z_m"])
    if traj is None or len(traj) == 0:
        print(f"dronegame plot: {d}: no trajectories.csv (sweep runs keep it with keep_runs: true): "
              "no snapshots", file=sys.stderr)
        return
    plans = load_numeric(os.path.join(d, "plans.csv"), ["time_s", "drone", "group", "k", "x_m", "y_m", "z_m"])
    obstacles = read_csv(os.path.join(d, "obstacles.csv"), text={"kind"})  # (written at the start)
    instants = np.unique(traj[:, 0])
    plan_times = np.unique(plans[:, 0]) if plans is not None and len(plans) else np.array([])
    if times is None:
        # Plan times the trajectories reach (a truncated file ends early) and hold (with
        # monitor.trajectories_every_s, not every plan time is an instant of the file).
        pool = np.array([t for t in plan_times if np.min(np.abs(instants - t)) < 1e-6])
        if len(pool) < 4:
            # (plans sparser than four over the run, monitor.plans_every_s: the control instants,
            # so that the snapshots still cover the run)
            pool = instants
        times = [pool[np.argmin(np.abs(pool - t))] for t in np.linspace(pool[0], pool[-1], 4)]
        times = sorted(set(times))
    chosen = []
    for t in times:
        t_snap = instants[np.argmin(np.abs(instants - t))]
        if abs(t_snap - t) > 1e-6 + 0.5 * (instants[1] - instants[0] if len(instants) > 1 else 0):
            end = summary.get("sim_time_s") if isinstance(summary, dict) else None
            why = ""
            if isinstance(end, (int, float)) and instants[-1] < t <= end + 1e-9:
                # trajectories.csv has a row per control instant that starts a period
                why = f"; the run's end, {end:g} s, starts no control period and has no row in trajectories.csv"
            raise BadInput(f"--times: {t:g} s is outside the run's control instants ({instants[0]:g} .. {instants[-1]:g} s{why})")
        if abs(t_snap - t) > 1e-6:
            print(f"dronegame plot: --times: {t:g} s is no control instant: drawn at {t_snap:g} s, the nearest",
                  file=sys.stderr)
        chosen.append(t_snap)
    for plane, (a, b), labels in (("xy", (3, 4), ("x [m]", "y [m]")), ("xz", (3, 5), ("x [m]", "z [m]"))):
        # One frame for every panel: the extent of the drones and their plans at the chosen times.
        shown = np.concatenate([traj[np.abs(traj[:, 0] - t) < 1e-9][:, [a, b]] for t in chosen])
        if len(plan_times):
            for t in chosen:
                p = plans[np.abs(plans[:, 0] - t) < 1e-9]
                if len(p):
                    shown = np.concatenate([shown, p[:, [a + 1, b + 1]]])
        pad = 0.5
        lim_a = (np.nanmin(shown[:, 0]) - pad, np.nanmax(shown[:, 0]) + pad)
        lim_b = (np.nanmin(shown[:, 1]) - pad, np.nanmax(shown[:, 1]) + pad)
        fig, axes = plt.subplots(1, len(chosen), figsize=(4.2 * len(chosen), 4.0), squeeze=False)
        fig.subplots_adjust(wspace=0.35)  # (each panel's axis label clear of the panel before it)
        for ax, t in zip(axes[0], chosen):
            now = traj[np.abs(traj[:, 0] - t) < 1e-9]
            draw_obstacles(ax, obstacles, plane)
            if len(plan_times):
                tp = plan_times[np.argmin(np.abs(plan_times - t))]
                if abs(tp - t) < 1e-6:
                    p = plans[np.abs(plans[:, 0] - tp) < 1e-9]
                    for drone in np.unique(p[:, 1]):
                        q = p[p[:, 1] == drone]
                        ax.plot(q[:, a + 1], q[:, b + 1], color=group_colour(q[0, 2]), lw=0.6, alpha=0.6)
            for g in np.unique(now[:, 2]):
                s = now[now[:, 2] == g]
                ax.scatter(s[:, a], s[:, b], s=9, color=group_colour(g), label=f"group {int(g)}", zorder=3)
            has_plan = len(plan_times) and abs(plan_times[np.argmin(np.abs(plan_times - t))] - t) < 1e-6
            ax.set_title(f"t = {t:g} s" + ("" if has_plan else "\n(no plans at this instant: monitor.plans_every_s)"),
                         fontsize=10 if has_plan else 8)
            ax.set_xlabel(labels[0])
            ax.set_ylabel(labels[1])
            ax.set_xlim(*lim_a)
            ax.set_ylim(*lim_b)
            spans = (lim_a[1] - lim_a[0], lim_b[1] - lim_b[0])
            if max(spans) < 4 * min(spans):  # true shapes (obstacles) unless that flattens it all
                ax.set_aspect("equal", adjustable="box")
        legend(axes[0][0], loc="best", fontsize=8)
        # (above the panels' titles, which take two lines where an instant has no plans)
        fig.suptitle(f"{summary['scenario']}, {summary['drones']} drones: positions and planned trajectories ({plane})",
                     y=1.04 if any(not (len(plan_times) and np.min(np.abs(plan_times - t)) < 1e-6) for t in chosen) else 0.98)
        save(fig, out, f"snapshots_{plane}.png", made)


def crossings_plot(d, out, summary, made):
    c = read_csv(os.path.join(d, "crossings.csv"), text={"plane"})
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), squeeze=False)
    planes = sorted(set(c["plane"])) if c["_rows"] else []
    for ax, plane in zip(axes[0], planes or ["x=0"]):
        sel = [i for i, p in enumerate(c["plane"]) if p == plane] if c["_rows"] else []
        horizontal = "y_m" if plane == "x=0" else "x_m"
        for g in sorted(set(c["group"][sel])) if sel else []:
            idx = [i for i in sel if c["group"][i] == g]
            ax.scatter(c[horizontal][idx], c["z_m"][idx], s=14, color=group_colour(g), label=f"group {int(g)}")
        ax.set_xlabel(f"{horizontal[0]} [m]")
        ax.set_ylabel("z [m]")
        ax.set_title(f"crossing points at {plane}")
        ax.set_aspect("equal", adjustable="datalim")
        if sel:
            legend(ax, fontsize=8)
    lane = summary.get("lane_index_at_crossings")
    for ax in axes[0][len(planes or ["x=0"]):]:
        ax.axis("off")
        lane_text = f"{lane:.3f}" if lane is not None else "n/a (one drone per group, or no crossings)"
        ax.text(0.0, 0.5, f"{summary.get('crossings', 0):g} crossings\nlane index at the crossings: {lane_text}",
                fontsize=11)
    save(fig, out, "crossings.png", made)


def min_distance_plot(d, out, ts, summary, made):
    fig, ax = plt.subplots(figsize=(8, 4))
    t = ts["time_s"]
    ax.plot(t, ts["min_distance_m"], label="any two drones")
    if not np.all(np.isnan(ts["min_distance_between_groups_m"])):
        ax.plot(t, ts["min_distance_between_groups_m"], label="between groups")
    if not np.all(np.isnan(ts["min_obstacle_distance_m"])):
        ax.plot(t, ts["min_obstacle_distance_m"], label="to obstacles (signed)")
    sep = summary.get("separation", {}).get("threshold_m", 0)
    if sep:
        ax.axhline(sep, color="red", ls="--", lw=1, label=f"separation {sep:g} m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("distance [m]")
    clearance = (summary.get("obstacle_events") or {}).get("clearance_m")
    if clearance and not np.all(np.isnan(ts["min_obstacle_distance_m"])):
        ax.axhline(clearance, color="tab:brown", ls=":", lw=1, label=f"obstacle clearance {clearance:g} m")
    # The losses of separation, found on the path between the instants (events.csv): marked at
    # their smallest distance, which the curves, taken at the instants, may not reach.
    events = read_csv(os.path.join(d, "events.csv"), text=set())  # (its header written at the start)
    if events["_rows"]:
        ax.scatter(events["min_time_s"], events["min_distance_m"], marker="v", s=22, color="red", zorder=3,
                   label="loss of separation: closest (between instants)")
    shown = np.concatenate([ts[k] for k in ("min_distance_m", "min_distance_between_groups_m", "min_obstacle_distance_m")] +
                           ([events["min_distance_m"]] if events["_rows"] else []))
    # A log scale when the distances span more than a decade (and none is negative: inside an
    # obstacle); within one decade a log axis has a single labelled tick. With a drone inside an
    # obstacle, a symmetric log scale, linear within 0.1 m of 0: a linear axis up to the groups'
    # 24 m had pressed the penetration, the threshold and the closest approach into a sliver.
    if np.nanmin(shown) > 0 and np.nanmax(shown) / np.nanmin(shown) > 10:
        ax.set_yscale("log")
        ax.yaxis.set_minor_formatter(matplotlib.ticker.FormatStrFormatter("%g"))  # (0.2, 0.3, ... read off)
        ax.tick_params(axis="y", which="minor", labelsize=6)
    elif np.nanmin(shown) <= 0:
        ax.axhline(0.0, color="0.3", lw=0.8)
        if np.nanmax(shown) > 1.0:
            ax.set_yscale("symlog", linthresh=0.1, linscale=1.5)
            ax.set_ylim(bottom=1.3 * np.nanmin(shown))  # (not down to -1 m: the depth is cm)
    obstacle = summary.get("obstacle_events", {}).get("events", 0)
    losses = summary["separation"]["events"]  # (null: monitor.separation_m 0, not looked for)
    ax.set_title(f"minimum distance over time ({'no' if losses is None else losses} loss-of-separation"
                 f"{' monitoring' if losses is None else ''}, {obstacle} obstacle events)")
    legend(ax, fontsize=8)
    save(fig, out, "min_distance.png", made)


def speed_plot(out, ts, made):
    fig, ax = plt.subplots(figsize=(8, 4))
    # (the two means nearly coincide when drones fly along their desired direction: dashed over solid)
    ax.plot(ts["time_s"], ts["mean_speed_mps"], label="mean speed", lw=2.5, alpha=0.6)
    ax.plot(ts["time_s"], ts["mean_speed_desired_mps"], "--", label="mean along the desired direction")
    ax.plot(ts["time_s"], ts["min_speed_mps"], label="slowest drone", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("speed [m/s]")
    ax.set_title("speed over time")
    legend(ax, fontsize=8)
    save(fig, out, "speed.png", made)


def lanes_plot(out, ts, made):
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(ts["time_s"], ts["lane_index"], color="tab:green")
    ax.set_ylim(-1.05, 1.05)
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("lane index")
    ax2 = ax.twinx()
    ax2.fill_between(ts["time_s"], ts["lane_crossings"], color="0.8", alpha=0.5, step="mid")
    ax2.set_ylabel("crossings in the window")
    ax2.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.set_zorder(ax2.get_zorder() + 1)
    ax.patch.set_visible(False)
    ax.set_title("lane index of the recent crossings (1: lanes, 0: mixed at random)")
    if np.all(np.isnan(ts["lane_index"])):
        ax.text(0.5, 0.5, "lane index undefined throughout: it needs crossings of both groups at one plane\n"
                "(no crossings in any window, the groups cross at planes of their own, or a group has one drone)",
                ha="center", va="center", fontsize=8, transform=ax.transAxes)
    save(fig, out, "lanes.png", made)


def flow_plot(d, out, made):
    f = read_csv(os.path.join(d, "flow.csv"), text=set())
    # Density and flow in panels of their own: at about 1 m/s their curves would coincide.
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    for g in sorted(set(f["group"])) if f["_rows"] else []:
        group = f["group"] == g
        plane = group & ~np.isnan(f["crossings"])  # the cell at the reference plane
        mid = 0.5 * (f["window_start_s"][plane] + f["window_end_s"][plane])
        axes[0].plot(mid, f["density_per_m"][plane], "o-", color=group_colour(g), label=f"group {int(g)}")
        axes[1].plot(mid, f["flow_per_s"][plane], "s-", color=group_colour(g), label=f"group {int(g)}")
        # (the last window of a run that ended inside it is partial: hollow, and out of the
        # flow-density panel, as the sweep's fundamental diagram leaves it out)
        part = plane & (f["partial"] != 0)
        if part.any():
            pm = 0.5 * (f["window_start_s"][part] + f["window_end_s"][part])
            for ax, col in ((axes[0], "density_per_m"), (axes[1], "flow_per_s")):
                ax.scatter(pm, f[col][part], s=60, facecolors="white", edgecolors=group_colour(g), zorder=3,
                           label=f"group {int(g)}: partial window")
        whole = group & (f["partial"] == 0)
        axes[2].scatter(f["density_per_m"][whole], f["flow_per_s"][whole], s=12, color=group_colour(g),
                        label=f"group {int(g)}")
    for ax, what in ((axes[0], "density [drones/m]"), (axes[1], "flow [drones/s]")):
        ax.set_xlabel("window centre [s]")
        ax.set_ylabel(what)
        ax.set_title(f"Edie {what.split()[0]} per window, at the plane", fontsize=10)
        legend(ax, fontsize=7)
    axes[2].set_xlabel("density [drones/m]")
    axes[2].set_ylabel("flow [drones/s]")
    axes[2].set_title("flow against density (one point per whole window and cell)", fontsize=10)
    fig.tight_layout()
    save(fig, out, "flow.png", made)


def delay_plot(d, out, summary, made):
    dr = read_csv(os.path.join(d, "drones.csv"), text=set())
    # One row per drone, at every checkpoint: fewer is a damaged file, not fewer drones.
    if isinstance(summary.get("drones"), int) and dr["_rows"] != summary["drones"]:
        raise BadInput(f"{os.path.join(d, 'drones.csv')}: {dr['_rows']} rows for the summary's "
                       f"{summary['drones']} drones: damaged")
    fig, ax = plt.subplots(figsize=(7, 4))
    groups = sorted(set(dr["group"])) if dr["_rows"] else []
    crossed = ~np.isnan(dr["delay_s"]) if dr["_rows"] else None
    # One set of bins for every group (bars of one width side by side), counts in whole drones.
    edges = np.histogram_bin_edges(dr["delay_s"][crossed], bins=20) if dr["_rows"] and crossed.any() else None
    values = [dr["delay_s"][(dr["group"] == g) & crossed] for g in groups]
    shown = [(g, v) for g, v in zip(groups, values) if len(v)]
    if shown:
        # How many of the group have a delay (crossed, and a free flight to compare with): the
        # mean is of those only, and a group most of which never crossed must not look quick.
        ax.hist([v for _, v in shown], bins=edges, color=[group_colour(g) for g, _ in shown],
                label=[f"group {int(g)} (mean {v.mean():.2f} s, {len(v)} of {int(np.sum(dr['group'] == g))} drones)"
                       for g, v in shown])
    else:
        ax.text(0.5, 0.5, "no drone crossed its plane", ha="center", va="center", transform=ax.transAxes)
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.set_xlabel("delay against free flight to the plane [s]")
    ax.set_ylabel("drones")
    ax.set_title("travel-time delay per drone")
    legend(ax, fontsize=8)
    save(fig, out, "delay.png", made)


def solver_plot(d, out, made, summary):
    s = read_csv(os.path.join(d, "solver.csv"), text={"termination"})
    algorithm = (summary.get("solver") or {}).get("algorithm", "game")
    if algorithm == "constant_velocity":
        # (no round, no cost: solver.csv's residual is 0 by definition, which a curve would show
        # as an acceleration of 0 asked for)
        fig, ax = plt.subplots(figsize=(8, 2.5))
        ax.axis("off")
        ax.text(0.5, 0.5, "constant_velocity plays no negotiation round: no solver figures\n"
                "(its acceleration towards the desired velocity: summary.json peak_accel_mps2)",
                ha="center", va="center", fontsize=10)
        save(fig, out, "solver.png", made)
        return
    if algorithm != "game":
        reactive_solver_plot(s, algorithm, out, made, accel_bound(d))
        return
    tol = (summary.get("solver") or {}).get("tolerance")
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    axes[0].plot(s["time_s"], s["iterations"], lw=0.8)
    axes[0].set_ylabel("iterations")
    # The convergence measure of every method: the step's Nash gap against solver.tolerance (a
    # symmetric-log axis, so that steps with a gap of 0 show at 0 instead of vanishing).
    linthresh = tol / 100.0 if tol else 1e-9
    axes[1].plot(s["time_s"], s["nash_gap"], lw=0.8, color="tab:purple", label="Nash gap")
    if tol:
        axes[1].axhline(tol, color="black", ls=":", lw=0.8, label=f"solver.tolerance {tol:g}")
    axes[1].set_yscale("symlog", linthresh=linthresh)
    axes[1].set_ylabel("Nash gap [J_i]")
    legend(axes[1], fontsize=8)
    axes[2].plot(s["time_s"], s["residual"], lw=0.8, color="tab:red")
    axes[2].set_yscale("symlog", linthresh=linthresh)
    axes[2].set_ylabel("residual")
    axes[3].plot(s["time_s"], s["gap_unconverged_drones"], lw=1.2, label="drones above tolerance (Nash gap)")
    axes[3].plot(s["time_s"], s["unconverged_drones"], lw=0.8, ls="--", label="unconverged drones (solver's count)")
    axes[3].plot(s["time_s"], s["diverged_drones"], lw=0.8, ls=":", label="diverged drones")
    axes[3].set_ylabel("drones")
    axes[3].set_xlabel("t [s]")
    legend(axes[3], fontsize=8)
    axes[0].set_title("solver convergence per control period")
    fig.tight_layout()
    save(fig, out, "solver.png", made)


def accel_bound(d):
    """game.accel_max_mps2 from the run's config.yaml (the resolved config), or None (unbounded)."""
    try:
        with open(os.path.join(d, "config.yaml")) as f:
            v = float((yaml.safe_load(f) or {}).get("game", {}).get("accel_max_mps2"))
    except (OSError, TypeError, ValueError, AttributeError, yaml.YAMLError):
        return None
    return v if math.isfinite(v) else None


def reactive_solver_plot(s, algorithm, out, made, bound=None):
    # A reactive planner has no cost, so no Nash gap and no iterations: what solver.csv says of
    # it is the largest acceleration asked for (its residual) and the drones the bound clipped.
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    axes[0].plot(s["time_s"], s["residual"], lw=0.8, color="tab:red")
    axes[0].set_ylabel("largest acceleration\nasked for [m/s^2]")
    if bound is not None:  # (what is asked for above it is clipped to it)
        axes[0].axhline(bound, color="0.3", ls="--", lw=1, label=f"game.accel_max_mps2 = {bound:g}")
        legend(axes[0], fontsize=8)
    axes[1].plot(s["time_s"], s["clipped_drones"], lw=1.0)
    axes[1].set_ylabel("drones clipped\nby the bound")
    axes[1].yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    axes[1].set_xlabel("t [s]")
    axes[0].set_title(f"{algorithm}: what it asked for per control period (a reactive planner: no Nash gap)")
    fig.tight_layout()
    save(fig, out, "solver.png", made)


def comm_plot(d, out, summary, made):
    # Written when the fault model is on (summary.json comm.active), and only then.
    active = bool((summary.get("comm") or {}).get("active"))
    c = read_csv(os.path.join(d, "comm.csv"), required=active, text=set())
    if c is None:
        return
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    sent = np.where(c["sent"] > 0, c["sent"], np.nan)
    axes[0].plot(c["time_s"], c["dropped"] / sent, lw=0.8, label="per period")
    # The run's share as a reference, on an axis from 0 (an axis from the data's minimum made the
    # period-to-period noise look large).
    total = float(np.nansum(c["dropped"])) / max(1.0, float(np.nansum(c["sent"])))
    axes[0].axhline(total, color="black", ls=":", lw=0.8, label=f"over the run: {total:.3g}")
    axes[0].set_ylim(0, max(1e-9, np.nanmax(c["dropped"] / sent) if np.any(~np.isnan(sent)) else 1.0) * 1.1)
    axes[0].set_ylabel("dropped share")
    legend(axes[0], fontsize=8)
    age = c["mean_prediction_age_s"]
    if np.all(np.isnan(age)):
        # (empty in every row: no prediction was used, e.g. every message lost)
        axes[1].text(0.5, 0.5, "no prediction used in any period\n(every message lost, or no live sender)",
                     ha="center", va="center", fontsize=8, transform=axes[1].transAxes)
        axes[1].set_yticks([])
    else:
        axes[1].plot(c["time_s"], age, lw=0.8, color="tab:purple")
        # From 0, as the dropped share (an axis from the data's minimum made noise look like a
        # rise); empty periods (nothing used yet: the first delay_s) are gaps.
        axes[1].set_ylim(0, max(1e-9, float(np.nanmax(age))) * 1.1)
    axes[1].set_ylabel("mean prediction age [s]")
    axes[1].set_xlabel("t [s]")
    axes[0].set_title("communication per control period (fault model)")
    save(fig, out, "comm.png", made)


def plot_run(d, out, times):
    summary = load_summary(os.path.join(d, "summary.json"))
    ts = read_csv(os.path.join(d, "timeseries.csv"), text=set())
    if ts["_rows"] == 0:
        raise BadInput(f"{d}/timeseries.csv: no rows")
    global RUN_LABEL
    comm = summary.get("comm") or {}
    faults = (f"; fault model on: dropped share {comm.get('dropped_share', 0):.3g}, mean prediction age "
              f"{comm['mean_prediction_age_s']:.3g} s" if comm.get("mean_prediction_age_s") is not None else
              f"; fault model on: dropped share {comm.get('dropped_share', 0):.3g}") if comm.get("active") else ""
    solver = summary.get("solver") or {}
    planner = solver.get("algorithm") or "?"
    if solver.get("method"):
        planner += f" ({solver['method']})"
    RUN_LABEL = (f"{os.path.basename(os.path.normpath(d))}: {summary.get('scenario')}, {summary.get('drones')} drones, seed "
                 f"{summary.get('seed')}, planner {planner}, {summary.get('mode')}{faults}"
                 f"{'' if summary.get('complete') else '; INCOMPLETE run'}")
    made = []
    snapshots(d, out, summary, times, made)
    crossings_plot(d, out, summary, made)
    min_distance_plot(d, out, ts, summary, made)
    speed_plot(out, ts, made)
    lanes_plot(out, ts, made)
    flow_plot(d, out, made)
    delay_plot(d, out, summary, made)
    solver_plot(d, out, made, summary)
    comm_plot(d, out, summary, made)
    return made


SWEEP_FIGURES = [
    ("min_distance_between_groups_m", "min distance between groups [m]"),
    ("min_distance_m", "min distance [m]"),
    ("avg_speed_desired_mps", "avg speed along desired [m/s]"),
    ("crossings", "drones that crossed"),
    ("mean_passage_speed_mps", "passage speed [m/s]"),
    ("mean_delay_s", "mean delay [s]"),
    ("throughput_per_s", "throughput [drones/s]"),
    ("lane_index_at_crossings", "lane index at crossings"),
    ("separation_events", "loss-of-separation events"),
    ("mean_iterations", "mean iterations"),
    ("unconverged_steps", "unconverged steps"),
    ("max_nash_gap", "max Nash gap [J_i]"),
    ("gap_unconverged_steps", "steps with a Nash gap above tolerance"),
    ("max_delay_s", "worst delay [s]"),
    ("peak_accel_mps2", "peak acceleration [m/s^2]"),
    ("obstacle_events", "obstacle events"),
    ("comm_dropped_share", "dropped share"),
    ("comm_mean_prediction_age_s", "mean prediction age [s]"),
    ("wall_time_s", "wall time [s]"),
]


def plot_sweep(d, out):
    t = read_csv(os.path.join(d, "table.csv"), backslash_escapes=True)
    header = list(t.keys())
    if "seed" not in header or header[0] != "run":
        raise BadInput(f"{d}/table.csv: not a sweep table (no run/seed columns)")
    axes_keys = header[1:header.index("seed")]
    made = []
    n = t["_rows"]
    if n == 0:
        raise BadInput(f"{d}/table.csv: no runs")

    def value(key, i):
        v = t[key][i]
        return v if isinstance(v, str) else float(v)

    # An interrupted sweep's runs that did not complete (complete = false: stopped part-way, or
    # never begun) are no results: their figures are left out, and each title says how many.
    if "complete" in t:
        done = [str(t["complete"][i]) == "true" for i in range(n)]
    else:
        done = [True] * n
    left_out = n - sum(done)
    if left_out == n:
        raise BadInput(f"{d}: none of its {n} runs completed (complete = false): nothing to plot "
                       "(resume the sweep: dronegame sweep ... --resume)")
    incomplete_note = f"; {left_out} INCOMPLETE left out" if left_out else ""
    # One shard of a sweep: its figures are of its runs only, and say so.
    shard = load_json(os.path.join(d, "shard.json")) if os.path.isfile(os.path.join(d, "shard.json")) else {}
    shard_note = f"; shard {shard.get('k')} of {shard.get('n')} only" if shard.get("n", 1) != 1 else ""
    if shard_note:
        print(f"dronegame plot: note: {d}: shard {shard.get('k')} of {shard.get('n')} of a sweep: its runs only "
              "(merge the shards for the whole sweep: dronegame merge)", file=sys.stderr)
    if left_out:
        print(f"dronegame plot: note: {d}: {left_out} of {n} runs did not complete (complete = false): "
              "left out of the figures", file=sys.stderr)

    # A sweep's `vary` axes each run the base point again: each copy but one is left out, as
    # sweep_report.py leaves it out (run_files.first_copies), so that it counts neither as a seed
    # nor in the bars.
    kept = first_copies([tuple(value(k, i) for k in axes_keys) + (value("seed", i),) for i in range(n)], done)
    copy = [not k for k in kept]
    distinct = sum(kept)

    def sort_key(v):
        return (isinstance(v, str), v)

    # Each run's planner (its summary.json): a reactive planner has no solver, so its runs'
    # solver figures (1 iteration, 0 steps unconverged: table.csv's placeholders) are no results
    # and are left out of those panels (they read as if ORCA had converged).
    def run_name(i):
        return t["run"][i] if isinstance(t["run"], list) else f"{int(t['run'][i]):04d}"

    def algorithm_of(i):
        f = os.path.join(d, "runs", run_name(i), "summary.json")
        if os.path.isfile(f):
            return (load_json(f).get("solver") or {}).get("algorithm") or "game"
        if "planner.algorithm" in t:
            return str(t["planner.algorithm"][i]).strip('"')
        return "game"
    solver_figures = {"mean_iterations", "unconverged_steps", "max_nash_gap", "gap_unconverged_steps"}
    if any(c in t for c in solver_figures):
        reactive = np.array([algorithm_of(i) != "game" for i in range(n)])
        if reactive.any():
            for c in solver_figures & set(t.keys()):
                t[c] = np.where(reactive, np.nan, np.asarray(t[c], dtype=float))

    def held_point(key, others):
        # The other swept keys' values in key's figure: a combination that runs have (each key's
        # own most common value, combined, may be a point no run has: a sweep's vary axes move
        # one at a time from the base), the one under which key takes the most values among the
        # completed runs, then the one with the most runs; on a tie the first in sorted order.
        combos = {}
        for i in range(n):
            if done[i] or not any(done):
                combos.setdefault(tuple(value(k, i) for k in others), []).append(i)
        best = min(combos, key=lambda c: (-len({value(key, i) for i in combos[c]}), -len(combos[c]),
                                          [sort_key(v) for v in c]))
        return dict(zip(others, best))

    for key in axes_keys:
        others = [k for k in axes_keys if k != key]
        base = held_point(key, others)
        same = [i for i in range(n) if all(value(k, i) == base[k] for k in others)]
        rows = [i for i in same if done[i] and not copy[i]]
        dropped = len([i for i in same if not done[i] and not copy[i]])
        if not rows:
            print(f"dronegame plot: note: {d}: no completed run against {key}: no sweep_{key.replace('.', '_')}.png",
                  file=sys.stderr)
            continue
        xs = sorted(set(value(key, i) for i in rows), key=sort_key)
        numeric = all(not isinstance(x, str) for x in xs)
        figs = [(c, label) for c, label in SWEEP_FIGURES if c in t]
        cols = 3
        nrows = math.ceil(len(figs) / cols)
        fig, grid = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.0 * nrows), squeeze=False)
        # (every comm figure 0 in every run: nothing dropped or late, which table.csv cannot tell
        # from the model off; a NaN means on, nothing used)
        comm_cols = [c for c in ("comm_dropped_share", "comm_mean_prediction_age_s") if c in t]
        fault_model_off = bool(comm_cols) and all(not np.any(t[c][rows]) for c in comm_cols)
        for ax, (c, label) in zip(grid.flat, figs):
            if np.all(np.isnan(t[c][rows])) or (c.startswith("comm_") and fault_model_off):
                # Said, not left out: a reader should see that nobody crossed, or that the fault
                # model was off, rather than miss a panel.
                why = ("0 in every run: nothing dropped or late\n(the fault model off, or faults that never bit)"
                       if c.startswith("comm_") and fault_model_off
                       else "no value in any run\n(not applicable: e.g. nobody crossed,\nor a reactive planner's solver figures)")
                ax.text(0.5, 0.5, why, ha="center", va="center", fontsize=8, transform=ax.transAxes)
                ax.set_xticks([])
                ax.set_yticks([])
                ax.set_title(label, fontsize=8)
                continue
            mean, lo, hi, pos = [], [], [], []
            for j, x in enumerate(xs):
                v = np.array([t[c][i] for i in rows if value(key, i) == x], dtype=float)
                v = v[~np.isnan(v)]
                if not len(v):
                    continue
                pos.append(x if numeric else j)
                mean.append(v.mean())
                lo.append(v.mean() - v.min())
                hi.append(v.max() - v.mean())
            ax.errorbar(pos, mean, yerr=[lo, hi], fmt="o-", capsize=3)
            ax.ticklabel_format(axis="y", useOffset=False)  # (1.0005 as such, not "1e-5+1")
            ax.set_ylabel(label, fontsize=8)
            ax.set_xlabel(key, fontsize=8)
            if not numeric:
                ax.set_xticks(range(len(xs)), [str(x) if str(x) else '""' for x in xs])  # (an empty text shown as such)
        for ax in list(grid.flat)[len(figs):]:
            ax.axis("off")
        # (seeds per point: an interrupted sweep's points may have fewer than the others)
        per_point = [len({value("seed", i) for i in rows if value(key, i) == x}) for x in xs]
        seeds = f"{min(per_point)}" if min(per_point) == max(per_point) else f"{min(per_point)}-{max(per_point)}"
        held = ", ".join(f"{k} = {base[k]:g}" if not isinstance(base[k], str) else f"{k} = {base[k]}" for k in others)
        fig.suptitle(f"{os.path.basename(os.path.abspath(d))}: figures of merit against {key}"
                     f"{' at ' + held if held else ''} ({len(rows)} of {distinct} runs"
                     f"{f'; {dropped} INCOMPLETE left out' if dropped else ''}{shard_note}; mean over {seeds} seeds, bars: min-max)",
                     fontsize=9)
        fig.tight_layout(rect=(0, 0, 1, 0.97))  # (room for the title)
        save(fig, out, f"sweep_{key.replace('.', '_')}.png", made)

    # The fundamental diagram: every window of every run, coloured by the first swept key.
    fig, ax = plt.subplots(figsize=(7, 5))
    key = axes_keys[0] if axes_keys else None
    points = 0
    cmap = plt.get_cmap("viridis")
    keys = sorted(set(value(key, i) for i in range(n)), key=lambda v: (isinstance(v, str), v)) if key else [None]
    labelled = set()
    read, absent = 0, []
    for i in range(n):
        if not done[i] or copy[i]:
            continue
        run = t["run"][i] if isinstance(t["run"], list) else f"{int(t['run'][i]):04d}"
        f = read_csv(os.path.join(d, "runs", run, "flow.csv"), required=False, text=set())
        if f is None:
            absent.append(run)
            continue
        read += 1
        if f["_rows"] == 0:
            continue
        full = (f["partial"] == 0) & (f["density_per_m"] > 0)  # whole windows with someone in them
        k = keys.index(value(key, i)) if key else 0
        colour = cmap(k / max(1, len(keys) - 1))
        ax.scatter(f["density_per_m"][full], f["flow_per_s"][full], s=10, color=colour, alpha=0.6,
                   label=(f"{key} = {value(key, i):g}" if not isinstance(value(key, i), str) else f"{key} = {value(key, i)}")
                   if key and value(key, i) not in labelled else None)
        if key:
            labelled.add(value(key, i))
        points += int(full.sum())
    ax.set_xlabel("density [drones/m]")
    ax.set_ylabel("flow [drones/s]")
    # (a run whose directory is not here, e.g. one a merge could not copy, is said, not counted)
    absent_note = f"; {len(absent)} runs' flow.csv not here, left out" if absent else ""
    if absent:
        print(f"dronegame plot: note: {d}: {len(absent)} completed runs have no runs/NNNN/flow.csv here (first: "
              f"{absent[0]}): left out of the fundamental diagram", file=sys.stderr)
    ax.set_title(f"fundamental diagram: {points} occupied windows of {read} runs{absent_note}{incomplete_note}{shard_note}",
                 fontsize=9)
    if points == 0:
        why = ("no whole window with a drone in the measurement region\n(a longer run, or a wider monitor.flow_region_m)"
               if read else "the runs' flow.csv are not here (no runs/NNNN/flow.csv)")
        ax.text(0.5, 0.5, why, ha="center", va="center", transform=ax.transAxes)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
    elif key:
        legend(ax, fontsize=7)
    save(fig, out, "fundamental_diagram.png", made)
    return made


def main():
    ap = argparse.ArgumentParser(prog="dronegame plot", description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--times", help="snapshot times [s], comma-separated (run directories)")
    a = ap.parse_args()
    d = a.dir
    if not os.path.isdir(d):
        raise BadInput(f"{d}: " + ("not a directory (a run or sweep directory is expected)" if os.path.exists(d)
                                   else "no such directory"))
    times = None
    if a.times:
        try:
            # (Python's float() also reads 1_0 as 10, which the config loader refuses)
            if "_" in a.times:
                raise ValueError
            times = [float(x) for x in a.times.split(",")]
        except ValueError:
            raise BadInput(f"--times: expected numbers separated by commas, got '{a.times}'")
        if any(not math.isfinite(x) for x in times):
            raise BadInput("--times: not a finite number")
    sweep = os.path.exists(os.path.join(d, "table.csv"))
    if not sweep and not os.path.exists(os.path.join(d, "summary.json")):
        # (before DIR/plots/ is made: a refusal leaves the directory as it was)
        if os.path.exists(os.path.join(d, "shard.json")):
            raise BadInput(f"{d}: a sweep with no table.csv yet: still running, or killed (resume it: "
                           "dronegame sweep ... --resume); plot it once its table is written")
        raise BadInput(f"{d}: neither a run directory (summary.json) nor a sweep directory (table.csv)")
    if sweep and times is not None:
        raise BadInput(f"--times: for a run directory's snapshots; {d} is a sweep directory (plot one of its runs: {d}/runs/NNNN)")
    # The figures are made in a directory of their own and moved into DIR/plots/ once all are
    # made: a refusal half-way (a damaged file read for a later figure) leaves DIR/plots/ as it
    # was, not some figures new and the others of an earlier state.
    out = os.path.join(d, "plots")
    try:
        work = tempfile.mkdtemp(prefix=".plots-", dir=d)
    except OSError:
        # (DIR itself read-only, its plots/ writable: made there instead)
        try:
            os.makedirs(out, exist_ok=True)
            work = tempfile.mkdtemp(prefix=".plots-", dir=out)
        except OSError as e:
            raise OSError(e.errno, e.strerror, out)
    # (a SIGTERM ends like Ctrl-C: the work directory is removed, plots/ left as it was)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    try:
        made = plot_sweep(d, work) if sweep else plot_run(d, work, times)
        os.makedirs(out, exist_ok=True)
        for p in made:
            os.replace(p, os.path.join(out, os.path.basename(p)))
            print(os.path.join(out, os.path.basename(p)))
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    run_main("plot", main)
