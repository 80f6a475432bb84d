#!/usr/bin/env bash
# Checks that a change leaves a run's outputs as they were: runs the shipped configs (in-process
# and distributed, both solver methods, practical and exact modes, communication faults and
# crashed planners) with two builds of dronegame and compares every CSV byte for byte, solver.csv
# apart from its wall-time columns, and summary.json apart from wall times (new members are
# listed, not failed). How the refactors of issue 10 were checked.
#   scripts/output_identity.sh OLD_BIN NEW_BIN OUT_DIR
# (OLD_BIN: e.g. a build of the previous commit: git worktree add /tmp/old HEAD~1 && cmake ...)
set -u
old=$1; new=$2; out=$3
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
runs=(
  "oneonone|$src/configs/oneonone.yaml --inprocess"
  "headon|$src/configs/headon.yaml --inprocess"
  "crossing|$src/configs/crossing.yaml --inprocess"
  "bottleneck|$src/configs/bottleneck.yaml --inprocess"
  "paper_exact|$src/configs/headon.yaml --inprocess --set scenario.drones=10 --set solver.method=paper --set swarm.rounds=exact --set sim.duration_s=8"
  "paper_r2_loss|$src/configs/headon.yaml --inprocess --set scenario.drones=20 --set solver.method=paper --set swarm.rounds=2 --set comm.loss=0.2 --set sim.duration_s=8"
  "newton_crash|$src/configs/headon.yaml --inprocess --set scenario.drones=12 --set comm.crash=3@2.0,7@4.5 --set comm.delay_s=0.2 --set sim.duration_s=8"
  "d_oneonone|$src/configs/oneonone.yaml --set sim.duration_s=6"
  "d_paper_exact|$src/configs/headon.yaml --set scenario.drones=10 --set solver.method=paper --set swarm.rounds=exact --set sim.duration_s=8 --set swarm.drones_per_process=3"
  "d_paper_r2_loss|$src/configs/headon.yaml --set scenario.drones=20 --set solver.method=paper --set swarm.rounds=2 --set comm.loss=0.2 --set sim.duration_s=8"
  "d_newton_crash|$src/configs/headon.yaml --set scenario.drones=12 --set comm.crash=3@2.0,7@4.5 --set comm.delay_s=0.2 --set sim.duration_s=8"
  "d_headon|$src/configs/headon.yaml"
)
fail=0
for r in "${runs[@]}"; do
  name=${r%%|*}; args=${r#*|}
  for which in old new; do
    bin=$old; [ $which = new ] && bin=$new
    rm -rf "$out/$which/$name"; mkdir -p "$out/$which"
    # shellcheck disable=SC2086
    "$bin" run $args --out "$out/$which/$name" > "$out/$which/$name.log" 2>&1 ||
      { echo "FAIL: $which $name exited $?"; fail=1; }
  done
  a=$out/old/$name; b=$out/new/$name
  for f in $(cd "$a" && find . -name '*.csv' -not -path './logs/*' | sort); do
    case $f in
      ./planners.csv | ./dds.csv) continue ;;  # wall times / delivery counts
      ./solver.csv)
        cols=$(head -1 "$a/$f" | tr ',' '\n' | grep -nvE '^(solve_s|max_drone_solve_s|mean_drone_solve_s)$' | cut -d: -f1 | paste -sd,)
        cmp -s <(cut -d, -f"$cols" "$a/$f") <(cut -d, -f"$cols" "$b/$f") || { echo "FAIL: $name $f"; fail=1; } ;;
      *) cmp -s "$a/$f" "$b/$f" || { echo "FAIL: $name $f"; fail=1; } ;;
    esac
  done
  /usr/bin/python3 - "$a/summary.json" "$b/summary.json" "$name" <<'PY' || fail=1
import json, sys
skip = ("wall", "solve_s", "startup_s", "relay_age", "created_utc", "git_commit", "seconds")
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if not any(s in k for s in skip)}
    return [strip(v) for v in o] if isinstance(o, list) else o
a, b = (strip(json.load(open(f))) for f in sys.argv[1:3])
bad = []
def diff(x, y, p):
    if isinstance(x, dict) and isinstance(y, dict):
        for k in sorted(set(x) | set(y)):
            if k not in x: print(f"note: {sys.argv[3]} summary: new {p}/{k}")
            elif k not in y: bad.append(f"{p}/{k} gone")
            else: diff(x[k], y[k], f"{p}/{k}")
    elif x != y: bad.append(f"{p}: {x} -> {y}")
diff(a, b, "")
for m in bad: print(f"FAIL: {sys.argv[3]} summary {m}")
sys.exit(1 if bad else 0)
PY
  echo "compared: $name"
done
[ $fail -eq 0 ] && echo "ok: every output identical" || echo "FAIL: outputs differ"
exit $fail
