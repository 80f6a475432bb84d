#!/usr/bin/env bash
# The main job: install, build, run a scenario distributed (a world, a monitor and one planner
# process per drone over Fast DDS on loopback), print its summary, and render its figures
# (DIR/plots/) and its run browser (DIR/view.html).
#   scripts/run.sh                      # the 100-drone head-on scenario, 100 planner processes
#   scripts/run.sh CONFIG [dronegame run options...]   # e.g. --inprocess, --set key=value
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
config=${1:-configs/headon.yaml}
[ $# -gt 0 ] && shift
name=$(basename "$config" .yaml)
out=runs/$name
# An --out of the caller's replaces the default (dronegame refuses --out twice).
# (the default directory is replaced run after run; one of the caller's only with its --replace)
args=(--replace)
while [ $# -gt 0 ]; do
  if [ "$1" = --out ] && [ $# -gt 1 ]; then out=$2; args=("${args[@]:1}"); shift 2; else args+=("$1"); shift; fi
done
rc=0
build/bin/dronegame run "$config" --out "$out" "${args[@]}" || rc=$?
[ -f "$out/summary.json" ] && cat "$out/summary.json"
if [ "$rc" -eq 0 ] || [ "$rc" -eq 4 ]; then  # complete (4: a planner was lost on the way)
  build/bin/dronegame plot "$out" >/dev/null && echo "figures: $out/plots/"
  build/bin/dronegame view "$out" >/dev/null && echo "run browser: $out/view.html"
fi
exit "$rc"
