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
