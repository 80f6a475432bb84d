#!/usr/bin/env bash
# The two solvers side by side, in one run, in process (2 cores, solver.threads 2): for each row
# of issue 11's table, the paper's relaxed co-state iteration as the configs ran it before
# (`solver.method: paper`, practical mode `swarm.rounds: 2` for the groups, exact for one-on-one)
# and the newton solve (`solver.method: newton`, sweeps to convergence, the shipped configs).
# Both report the same convergence measure, the Nash gap of every control step (solver.csv,
# summary.json solver.gap_unconverged_steps, above solver.tolerance); the paper's own count
# (co-state residual at the iteration cap) is shown beside it.
#
#   bash bench/solver_compare.sh            # the rows of the table, 40 s simulated (500: 20 s)
#   BIG=1 bash bench/solver_compare.sh      # also 1000 and 5000 drones head-on, density kept
#                                           # (newton only: the paper scheme would take hours)
#   ROWS="headon100 oneonone_T10" bash bench/solver_compare.sh
#   BEFORE=/path/to/old/dronegame bash bench/solver_compare.sh
#                                           # also the newton rows with another build (a worktree
#                                           # of an earlier commit), method "newton (before)",
#                                           # except the rows in BEFORE_SKIP (default the
#                                           # 5000-drone row, 25 min with the build of 76ece41)
#   BIN=/path/to/dronegame ...              # the build measured (default build/bin/dronegame)
#   METHODS=newton ...                      # only these methods of each row
# Paths are taken from the repository root.
# Prints a Markdown table; run directories under $OUT (default runs/bench/solver).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-build/bin/dronegame}
out=${OUT:-runs/bench/solver}
mkdir -p "$out"

# name | config | drones | extra --set ... (space separated) | methods
rows_all=(
  "oneonone_T10|configs/oneonone.yaml|2|game.horizon_s=10|paper newton"
  "headon100|configs/headon.yaml|100||paper newton"
  "headon200|configs/headon.yaml|200||paper newton"
  "crossing200|configs/crossing.yaml|200||paper newton"
  "bottleneck100|configs/bottleneck.yaml|100||paper newton"
  "bottleneck100_beta0_100|configs/bottleneck.yaml|100|game.beta0=100|paper newton"
  "bottleneck100_d0_0.2|configs/bottleneck.yaml|100|game.d0_m=0.2|paper newton"
  "headon500_20s|configs/headon.yaml|500|sim.duration_s=20|paper newton"
)
if [ "${BIG:-0}" = 1 ]; then
  rows_all+=("headon1000_density|configs/headon.yaml|1000|scenario.keep_density=true|newton")
  rows_all+=("headon5000_density|configs/headon.yaml|5000|scenario.keep_density=true|newton")
fi

# The machine's speed when the table is made: its wall times move with it by 40% and more from
# one session to the next (README), so this build's best response is timed before the table and
# after it (bench/best_response_ab.sh, fastest of its REPS; skipped without best_response_bench
# next to the dronegame measured, e.g. an installed tree).
machine_check() {
  local dir; dir=$(dirname "$bin")
  if [ ! -x "$dir/best_response_bench" ]; then
    echo "machine check ($1 the table): skipped, no $dir/best_response_bench"
    return
  fi
  echo "machine check ($1 the table): one newton best response of this build, $(BIN=$dir BEFORE=none ROUNDS=1 bash bench/best_response_ab.sh | tail -1 | sed 's/^ *//')"
}
machine_check before
echo
echo "| run | method | drones | steps | unconverged (Nash gap > tol) | unconverged (paper's own count) | diverged | max Nash gap | min distance [m] | between groups [m] | wall [s] | us per drone-step | sim s / wall s |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for row in "${rows_all[@]}"; do
  IFS='|' read -r name config n extra methods <<<"$row"
  if [ -n "${ROWS:-}" ] && [[ " $ROWS " != *" $name "* ]]; then continue; fi
  if [ -n "${METHODS:-}" ]; then  # only these of the row's methods
    keep=""
    for m in $methods; do [[ " $METHODS " == *" $m "* ]] && keep="$keep $m"; done
    methods=${keep# }
  fi
  if [ -n "${BEFORE:-}" ] && [[ " $methods " == *" newton "* ]] &&
     [[ " ${BEFORE_SKIP-headon5000_density} " != *" $name "* ]]; then
    methods="$methods newton_before"
  fi
  for label in $methods; do
    method=${label%_before}
    run_bin=$bin
    [ "$label" = newton_before ] && run_bin=$BEFORE
    sets=(--set "scenario.drones=$n" --set "solver.method=$method")
    for kv in $extra; do sets+=(--set "$kv"); done
    if [ "$method" = paper ] && [ "$config" != configs/oneonone.yaml ]; then
      sets+=(--set swarm.rounds=2)  # how the group configs ran the paper scheme
    fi
    dir="$out/${name}_$label"
    "$run_bin" run "$config" --inprocess --out "$dir" --replace "${sets[@]}" >"$out/${name}_$label.log" 2>&1
    [ "$label" = newton_before ] && method="newton (before)"
    /usr/bin/python3 - "$dir/summary.json" "$name" "$method" "$n" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); name, method, n = sys.argv[2], sys.argv[3], int(sys.argv[4])
v = s["solver"]; steps = s["steps"]; w = s["wall_time_s"]
between = s.get("min_distance_between_groups_m")
fmt = lambda x: "" if x is None else f"{x:.3f}"
gap = v.get("max_nash_gap")
print(f"| {name} | {method} | {n} | {steps} | {v['gap_unconverged_steps']} | {v['unconverged_steps']} | "
      f"{v['diverged_steps']} | {'' if gap is None else f'{gap:.2g}'} | {fmt(s['min_distance_m'])} | {fmt(between)} | "
      f"{w:.1f} | {1e6 * w / steps / n:.0f} | {s['sim_seconds_per_wall_second']:.2f} |")
PY
  done
done
echo
machine_check after
