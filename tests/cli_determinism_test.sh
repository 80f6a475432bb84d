#!/usr/bin/env bash
# Two runs with the same config and seed write byte-identical trajectories and analytics; another
# seed differs.
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
args=(--inprocess --set scenario.drones=20 --set sim.duration_s=4)
"$bin" run "$src/configs/headon.yaml" "${args[@]}" --out "$tmp/a" >/dev/null
"$bin" run "$src/configs/headon.yaml" "${args[@]}" --out "$tmp/b" >/dev/null
"$bin" run "$src/configs/headon.yaml" "${args[@]}" --set scenario.seed=2 --out "$tmp/c" >/dev/null
cmp "$tmp/a/trajectories.csv" "$tmp/b/trajectories.csv"
cmp "$tmp/a/crossings.csv" "$tmp/b/crossings.csv"
cmp "$tmp/a/config.yaml" "$tmp/b/config.yaml"
for f in timeseries.csv flow.csv drones.csv events.csv obstacle_events.csv plans.csv; do cmp "$tmp/a/$f" "$tmp/b/$f"; done
if cmp -s "$tmp/a/trajectories.csv" "$tmp/c/trajectories.csv"; then
  echo "FAIL: seed 2 wrote the same trajectories as seed 1"; exit 1
fi
# A run directory alone reproduces the run: its config.yaml (every key resolved, the seed
# included) and manifest.json (commit, command line, the command to rerun it).
"$bin" run "$tmp/c/config.yaml" --inprocess --out "$tmp/again" >/dev/null 2>&1
cmp "$tmp/c/trajectories.csv" "$tmp/again/trajectories.csv" || { echo "FAIL: config.yaml of a run does not reproduce it"; exit 1; }
/usr/bin/python3 - "$tmp/c/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
assert m["seed"] == "2" and m["mode"] == "inprocess", m
assert "--set" in m["command_line"] and "scenario.seed=2" in m["command_line"], m["command_line"]
assert m["git_commit"] and m["git_commit"] != "unknown", m["git_commit"]
assert "seed: 2" in m["config"] and m["reproduce"].endswith("--inprocess"), m["reproduce"]
PY
# manifest.json's `reproduce` pasted into a shell reruns it, also from a directory whose name has a
# space and a quote (the command's words are quoted for a POSIX shell).
odd="$tmp/it's a run"
"$bin" run "$src/configs/headon.yaml" "${args[@]}" --set scenario.seed=2 --out "$odd" >/dev/null
again=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["reproduce"])' "$odd/manifest.json")
(PATH=/usr/bin:/bin; eval "$again") >/dev/null 2>&1 || { echo "FAIL: reproduce does not run: $again"; exit 1; }
cmp "$odd/trajectories.csv" "$odd-again/trajectories.csv" || { echo "FAIL: reproduce ($again) did not reproduce the run"; exit 1; }
# Made with a relative --out with a trailing slash, it reruns from another directory, beside the
# run (it named a path relative to where the run was started, and put DIR/-again inside DIR).
(cd "$tmp" && "$bin" run "$src/configs/headon.yaml" "${args[@]}" --out rel/ >/dev/null)
again=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["reproduce"])' "$tmp/rel/manifest.json")
(cd / && PATH=/usr/bin:/bin && eval "$again") >/dev/null 2>&1 || { echo "FAIL: reproduce from / does not run: $again"; exit 1; }
[ -d "$tmp/rel-again" ] && [ ! -e "$tmp/rel/-again" ] || { echo "FAIL: reproduce's --out: $again"; exit 1; }
cmp "$tmp/rel/trajectories.csv" "$tmp/rel-again/trajectories.csv" || { echo "FAIL: reproduce ($again) from / differs"; exit 1; }
# A sweep's run is reproduced too: its `reproduce` goes beside the sweep (SWEEP-NNNN-again), since
# an --out inside a sweep's directory is refused.
printf 'base: %s\nkeep_runs: true\nseeds: [1, 2]\nset:\n  scenario.drones: 4\n  sim.duration_s: 1\n' "$src/configs/headon.yaml" > "$tmp/sw.yaml"
"$bin" sweep "$tmp/sw.yaml" --out "$tmp/sw" --jobs 1 >/dev/null 2>&1 || { echo "FAIL: the sweep did not run"; exit 1; }
again=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["reproduce"])' "$tmp/sw/runs/0001/manifest.json")
(cd / && PATH=/usr/bin:/bin && eval "$again") >/dev/null 2>&1 || { echo "FAIL: a sweep run's reproduce does not run: $again"; exit 1; }
cmp "$tmp/sw/runs/0001/trajectories.csv" "$tmp/sw-0001-again/trajectories.csv" || { echo "FAIL: $again did not reproduce the sweep's run"; exit 1; }
# A relative path in the config (swarm.dds_profile, swarm.security_dir) is the working
# directory's, held absolute: config.yaml reruns the run from anywhere.
(cd "$src" && "$bin" check configs/oneonone.yaml --set swarm.dds_profile=configs/dds/loopback.xml) |
  grep -qx "  dds_profile: \"$(cd "$src" && pwd -P)/configs/dds/loopback.xml\"" ||
  { echo "FAIL: a relative swarm.dds_profile is not resolved against the working directory"; exit 1; }
rows=$(($(wc -l < "$tmp/a/trajectories.csv") - 1))
[ "$rows" -eq $((20 * 40)) ] || { echo "FAIL: $rows rows, want 800"; exit 1; }
echo "ok: identical trajectories and analytics for the same seed ($rows rows), different for another; config.yaml reproduces a run"
