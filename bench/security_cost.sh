#!/usr/bin/env bash
# What DDS Security costs: the same distributed run open and with swarm.security on (a run-local
# CA, authentication, access control, encrypted traffic; docs/distributed.md), alternately, REPEAT
# times each. Head-on, N drones (default 100) in P planner processes (default 4), 40 s simulated.
# Prints a Markdown table: wall, startup, CPU seconds, the material's making, and whether the
# trajectories are the same as the open run's.
#   bash bench/security_cost.sh [N [P]]
# Environment: REPEAT (default 2), DURATION (simulated seconds, default 40), ROUNDS (swarm.rounds,
# default exact), OUT (default runs/bench_security), BEFORE (another build's dronegame, next to
# its dronegame-* children and share/: its open and secured runs alternate with this build's, in
# the same pass, and the table gets a build column).
# Each secured row's ratio is its wall time over the open run's of the same build and pass.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin/dronegame
n=${1:-100}; procs=${2:-4}
repeat=${REPEAT:-2}; duration=${DURATION:-40}; rounds=${ROUNDS:-exact}
out=${OUT:-runs/bench_security}
mkdir -p "$out"
per=$(((n + procs - 1) / procs))
args=(--set scenario.drones="$n" --set swarm.drones_per_process="$per" --set sim.duration_s="$duration"
      --set swarm.rounds="$rounds")
echo "Head-on, $n drones in $procs planner processes, swarm.rounds=$rounds, $duration s simulated; machine: $(nproc) cores"
echo
builds=(now); declare -A bins=([now]=$bin)
if [ -n "${BEFORE:-}" ]; then
  [ -x "$BEFORE" ] || { echo "BEFORE=$BEFORE: not an executable" >&2; exit 2; }
  builds+=(before); bins[before]=$BEFORE
fi
echo "| run | build | security | wall [s] | ratio to open | startup [s] | CPU [s] | material [s] | same trajectories as open |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for i in $(seq 1 "$repeat"); do
  for b in "${builds[@]}"; do
    open_wall=
    for mode in off on; do
      dir=$out/${b}_${mode}_$i
      t0=$(date +%s.%N)
      ${bins[$b]} run configs/headon.yaml --out "$dir" --replace "${args[@]}" --set swarm.security="$mode" \
        > /dev/null 2> "$dir.log" || { echo "| $i | $b | $mode | failed: see $dir.log |"; continue; }
      t1=$(date +%s.%N)
      # (the launcher's line since 3b93224, and before it, for a BEFORE build)
      material=$(sed -n -e 's/.*DDS Security, made in \([0-9.]*\) s: .*/\1/p' \
        -e 's/.*DDS Security: .* (\([0-9.]*\) s): .*/\1/p' "$dir.log" | head -1); material=${material:--}
      same=-
      if [ "$mode" = on ]; then
        same=no; cmp -s "$out/${b}_off_$i/trajectories.csv" "$dir/trajectories.csv" && same=yes
      fi
      wall=$(/usr/bin/env python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$t1")
      [ "$mode" = off ] && open_wall=$wall
      PYTHONPATH="$PWD/bench" /usr/bin/env python3 - "$dir" "$i" "$b" "$mode" "$wall" "${open_wall:-nan}" "$material" "$same" <<'PY'
import json, sys
from process_cpu import process_cpu
d, i, b, mode, wall, open_wall, material, same = sys.argv[1:]
s = json.load(open(f"{d}/summary.json"))
cpu, _ = process_cpu(d)
ratio = "-" if mode == "off" else f"{float(wall) / float(open_wall):.2f}"
print(f"| {i} | {b} | {mode} | {float(wall):.1f} | {ratio} | {s['distributed']['startup_s']:.2f} | {cpu:.1f} | {material} | {same} |")
PY
    done
  done
done
