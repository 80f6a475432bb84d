#!/usr/bin/env bash
# The main job: install, build, run a scenario and print its summary.
#   scripts/run.sh                      # the 100-drone head-on scenario, in-process
#   scripts/run.sh CONFIG [dronegame run options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
config=${1:-configs/headon.yaml}
[ $# -gt 0 ] && shift
name=$(basename "$config" .yaml)
out=runs/$name
build/bin/dronegame run "$config" --inprocess --out "$out" "$@"
cat "$out/summary.json"
