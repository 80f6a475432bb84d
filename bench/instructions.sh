#!/usr/bin/env bash
# Instructions an in-process run executes, counted by callgrind (valgrind): repeatable to a few
# parts in a million, where wall times on this machine vary by 10-20% from one run to the next. For
# comparing two builds of a change that should not change the trajectories (byte-identical cuts).
#
#   bash bench/instructions.sh                  # 200 drones head-on, 6 s simulated, one thread
#   BEFORE=/tmp/old/build/bin/dronegame bash bench/instructions.sh   # and another build, same run
#   bash bench/instructions.sh configs/crossing.yaml --set scenario.drones=100 --set sim.duration_s=4
#                                               # a config and its settings (no defaults added)
# Prints each build's total and top functions, and whether the trajectories are the same. Paths
# (BIN, BEFORE, OUT, the config) are taken from the current directory.
# Needs valgrind (Debian valgrind). ~1 min per build at the default size.
set -euo pipefail
for tool in valgrind callgrind_annotate; do
  command -v "$tool" >/dev/null || { echo "instructions.sh: $tool not found (apt-get install valgrind)" >&2; exit 2; }
done
repo=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -eq 0 ]; then
  set -- "$repo/configs/headon.yaml" --set scenario.drones=200 --set sim.duration_s=6
fi
config=$(realpath -m "$1"); shift
[ -f "$config" ] || { echo "instructions.sh: no config $config" >&2; exit 2; }
out=$(realpath -m "${OUT:-$repo/runs/bench/instructions}")
mkdir -p "$out"
builds=("$(realpath -m "${BIN:-$repo/build/bin/dronegame}")")
[ -n "${BEFORE:-}" ] && builds+=("$(realpath -m "$BEFORE")")
for q in "${!builds[@]}"; do
  b=${builds[$q]}
  valgrind --tool=callgrind --callgrind-out-file="$out/callgrind.$q" "$b" run "$config" --inprocess \
    --out "$out/run.$q" --replace --set solver.threads=1 "$@" >"$out/log.$q" 2>&1 ||
    { echo "instructions.sh: $b failed, see $out/log.$q" >&2; exit 1; }
  total=$(sed -n 's/^==[0-9]*== Collected : //p' "$out/log.$q")
  echo "## $b: $total instructions"
  { callgrind_annotate "$out/callgrind.$q" | grep -E '^ *[0-9,]+ \(' | sed -n 2,11p |
    sed -E 's/^( *[0-9,]+ \([ 0-9.]+%\)) +[^:]*:([^(]*).*/\1  \2/' | cut -c1-120; } || true
done
if [ ${#builds[@]} -eq 2 ]; then
  if cmp -s "$out/run.0/trajectories.csv" "$out/run.1/trajectories.csv"; then
    echo "trajectories: the same"
  else
    echo "trajectories: DIFFERENT"
  fi
fi
