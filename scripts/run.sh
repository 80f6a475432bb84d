#!/usr/bin/env bash
# The main job: install, build, run a scenario distributed (a world, a monitor and one planner
# process per drone over Fast DDS on loopback) and print its summary.
#   scripts/run.sh                      # the 100-drone head-on scenario, 100 planner processes
#   scripts/run.sh CONFIG [dronegame run options...]   # e.g. --inprocess, --set key=value
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
config=${1:-configs/headon.yaml}
[ $# -gt 0 ] && shift
name=$(basename "$config" .yaml)
out=runs/$name
build/bin/dronegame run "$config" --out "$out" "$@"
cat "$out/summary.json"
