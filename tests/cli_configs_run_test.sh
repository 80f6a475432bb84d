#!/usr/bin/env bash
# Every shipped config validates as it is and runs (shortened, smaller) to a complete summary.
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for cfg in "$src"/configs/*.yaml; do
  name=$(basename "$cfg" .yaml)
  "$bin" check "$cfg" > "$tmp/$name.resolved.yaml"
  extra=()
  [ "$name" != oneonone ] && extra=(--set scenario.drones=10)
  "$bin" run "$cfg" --inprocess --out "$tmp/$name" --set sim.duration_s=1 "${extra[@]}" >/dev/null
  grep -q '"complete": true' "$tmp/$name/summary.json"
  for f in summary.json trajectories.csv crossings.csv config.yaml solver.csv; do
    [ -s "$tmp/$name/$f" ] || { echo "FAIL: $name: $f missing"; exit 1; }
  done
  echo "ok: $name"
done
# The summary names the sweeps' schedule and colouring as the config sets them.
grep -q '"schedule": "gauss_seidel"' "$tmp/headon/summary.json"
grep -q '"colouring": "greedy"' "$tmp/headon/summary.json"
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/saturation" --set sim.duration_s=1 \
  --set scenario.drones=10 --set solver.colouring=saturation >/dev/null
grep -q '"colouring": "saturation"' "$tmp/saturation/summary.json" ||
  { echo "FAIL: summary.json does not name the colouring"; exit 1; }
echo "ok: the summary names the colouring"
# and says null where the method has no sweeps (paper) or the sweeps no colouring (jacobi)
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/paper" --set sim.duration_s=0.3 \
  --set scenario.drones=4 --set solver.method=paper >/dev/null
solver_names() { python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))["solver"]; print(s["method"], s["schedule"], s["colouring"])' "$1"; }
[ "$(solver_names "$tmp/paper/summary.json")" = "paper None None" ] ||
  { echo "FAIL: the paper scheme's summary names sweeps it has not: $(solver_names "$tmp/paper/summary.json")"; exit 1; }
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/jacobi" --set sim.duration_s=0.3 \
  --set scenario.drones=4 --set solver.schedule=jacobi >/dev/null
[ "$(solver_names "$tmp/jacobi/summary.json")" = "newton jacobi None" ] ||
  { echo "FAIL: the Jacobi sweeps' summary names a colouring: $(solver_names "$tmp/jacobi/summary.json")"; exit 1; }
echo "ok: null where the method has no sweeps or the sweeps no colouring"
# Separation monitoring off (monitor.separation_m: 0): no events are looked for, so the counts
# are null and timeseries.csv's separation_open empty (they said 0: no loss of separation).
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/sep0" --set sim.duration_s=0.3 \
  --set scenario.drones=4 --set monitor.separation_m=0 >/dev/null
sep() { python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); print(s["separation_events"], s["separation_total_s"], s["separation"]["events"], s["separation"]["total_duration_s"])' "$1"; }
[ "$(sep "$tmp/sep0/summary.json")" = "None None None None" ] && [ "$(sep "$tmp/jacobi/summary.json")" = "0 0 0 0" ] &&
  [ "$(tail -1 "$tmp/sep0/timeseries.csv" | awk -F, '{ print $NF }')" = "" ] &&
  [ "$(tail -1 "$tmp/jacobi/timeseries.csv" | awk -F, '{ print $NF }')" = "0" ] ||
  { echo "FAIL: separation off: $(sep "$tmp/sep0/summary.json"), $(tail -1 "$tmp/sep0/timeseries.csv")"; exit 1; }
echo "ok: separation monitoring off is null, not 0"
# A run of 1 ms simulated at a control period of 1 us: its lone flights (the delays' reference)
# covered 10 s more than the run, 10^7 periods flown before the run began, without a word (a
# probe stopped it after 120 s); they cover twice the run when it is shorter than 10 s.
rc=0
timeout 60 "$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/tiny_period" --set game.step_s=1e-6 \
  --set game.horizon_s=1e-4 --set control.period_s=1e-6 --set sim.duration_s=1e-3 --set monitor.plans_every_s=0 \
  --set monitor.checkpoint_every_s=1e-3 --set monitor.flow_window_s=1e-3 --set monitor.lane_window_s=1e-3 \
  --set comm.max_age_s=0.01 > /dev/null 2>&1 || rc=$?
[ "$rc" -eq 0 ] && grep -q '"complete": true' "$tmp/tiny_period/summary.json" ||
  { echo "FAIL: a run of 1 ms at a 1 us period: exit $rc (124: the 60 s timeout)"; exit 1; }
# (its line says how long it ran: "after 0.0 s simulated" before)
"$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/tiny_period" --replace --set game.step_s=1e-6 \
  --set game.horizon_s=1e-4 --set control.period_s=1e-6 --set sim.duration_s=1e-3 --set monitor.plans_every_s=0 \
  --set monitor.checkpoint_every_s=1e-3 --set monitor.flow_window_s=1e-3 --set monitor.lane_window_s=1e-3 \
  --set comm.max_age_s=0.01 2>/dev/null | grep -q "complete after 0.001 s simulated" ||
  { echo "FAIL: the 1 ms run's line does not say 0.001 s"; exit 1; }
echo "ok: a run of 1 ms at a 1 us period completes"
# monitor.trajectories_every_s thins trajectories.csv to the instants of every 1 s, and nothing
# else: every other file, and summary.json but its wall-clock figures, as the full run's.
for every in 0 1; do
  "$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/every$every" --set scenario.drones=6 \
    --set sim.duration_s=3 --set monitor.trajectories_every_s=$every > /dev/null 2>&1
done
awk -F, 'NR == 1 || $1 == int($1)' "$tmp/every0/trajectories.csv" | cmp - "$tmp/every1/trajectories.csv" ||
  { echo "FAIL: the thinned trajectories.csv is not the full one's rows at 0, 1, 2 s"; exit 1; }
[ "$(wc -l < "$tmp/every1/trajectories.csv")" -eq 19 ] || { echo "FAIL: not 3 instants of 6 drones"; exit 1; }
for f in timeseries events drones plans flow crossings solver; do
  cmp -s <(cut -d, -f1-8 "$tmp/every0/$f.csv") <(cut -d, -f1-8 "$tmp/every1/$f.csv") ||
    { echo "FAIL: $f.csv changed with monitor.trajectories_every_s"; exit 1; }
done
same_summary() { python3 -c 'import json, sys
s = [json.load(open(f)) for f in sys.argv[1:]]
for d in s:
  for k in ("wall_time_s", "sim_seconds_per_wall_second", "wall_us_per_drone_step"): d.pop(k, None)
  d["solver"] = {k: v for k, v in d.get("solver", {}).items() if "_s" not in k}
sys.exit(0 if s[0] == s[1] else 1)' "$@"; }
same_summary "$tmp/every0/summary.json" "$tmp/every1/summary.json" || { echo "FAIL: summary.json changed"; exit 1; }
echo "ok: monitor.trajectories_every_s thins trajectories.csv alone"
# summary.json's separation.between_groups: events.csv's events of pairs of two groups (the start
# formation's own pairs left out), recounted here.
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/between" --set scenario.drones=20 \
  --set sim.duration_s=20 --set monitor.separation_m=0.5 > /dev/null 2>&1
python3 - "$tmp/between" <<'PY' || { echo "FAIL: separation.between_groups is not events.csv's between-group events"; exit 1; }
import csv, json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))["separation"]
ev = list(csv.DictReader(open(d + "/events.csv")))
b = [e for e in ev if e["group_a"] != e["group_b"]]
w = s["between_groups"]
assert len(b) > 0 and len(b) < len(ev), (len(b), len(ev))
assert w["events"] == len(b), (w, len(b))
assert abs(w["total_duration_s"] - sum(float(e["duration_s"]) for e in b)) < 1e-6, w
assert abs(w["worst_min_distance_m"] - min(float(e["min_distance_m"]) for e in b)) < 1e-9, w
PY
echo "ok: separation.between_groups counts the pairs of two groups alone"
