#!/usr/bin/env bash
# --out: a directory another run is writing into is refused, one holding an earlier run is
# refused unless --replace (which empties it first: no stale file of the earlier run is left), a
# non-empty directory that holds no run is never touched, a file is no directory; every
# directory a run leaves passes tests/check_run_dir.py.
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
fail=0
cfg=$src/configs/headon.yaml
small=(--inprocess --set scenario.drones=4 --set sim.duration_s=2)
want() {  # want CODE "fragment" args...
  local code=$1 frag=$2; shift 2
  local out rc
  out=$("$bin" "$@" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -qF -- "$frag" <<<"$out"; then
    echo "FAIL (exit $rc, want $code and '$frag'): $*"; echo "$out" | tail -3; fail=1; return
  fi
  echo "ok: exit $code: $frag"
}
want 0 "complete" run "$cfg" "${small[@]}" --out "$tmp/a"
want 2 "holds an earlier run; --replace empties it first" run "$cfg" "${small[@]}" --out "$tmp/a"
touch "$tmp/a/stale.csv"; mkdir -p "$tmp/a/logs"; touch "$tmp/a/logs/planner-99.log"
want 0 "complete" run "$cfg" "${small[@]}" --out "$tmp/a" --replace
[ ! -e "$tmp/a/stale.csv" ] && [ ! -e "$tmp/a/logs/planner-99.log" ] && echo "ok: --replace left nothing of the earlier run" ||
  { echo "FAIL: stale files kept"; fail=1; }
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/a" > /dev/null || { echo "FAIL: check_run_dir on the replaced run"; fail=1; }
mkdir -p "$tmp/mine"; echo keep > "$tmp/mine/notes.txt"
want 2 "not empty and holds no dronegame run" run "$cfg" "${small[@]}" --out "$tmp/mine" --replace
[ "$(cat "$tmp/mine/notes.txt")" = keep ] && echo "ok: a directory without a run is never touched" || { echo "FAIL: notes.txt"; fail=1; }
touch "$tmp/afile"
want 2 "exists and is not a directory" run "$cfg" "${small[@]}" --out "$tmp/afile"
# Two runs into one directory at once: the second is refused while the first writes.
"$bin" run "$cfg" --inprocess --set scenario.drones=16 --set sim.duration_s=20000 --set monitor.checkpoint_every_s=1 --out "$tmp/b" > "$tmp/b.log" 2>&1 &
first=$!
for i in $(seq 1 100); do [ -s "$tmp/b/trajectories.csv" ] && break; sleep 0.05; done
want 2 "another run is writing into this directory (claimed by pid $first; held by it or by the processes it started)" run "$cfg" "${small[@]}" --out "$tmp/b"
want 2 "another run is writing into this directory" run "$cfg" "${small[@]}" --out "$tmp/b" --replace
want 2 "another run is writing into this directory" sweep "$src/configs/sweeps/table1.yaml" --out "$tmp/b" --replace
kill -INT "$first"; wait "$first"
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/b" > /dev/null || { echo "FAIL: check_run_dir on the interrupted run"; fail=1; }
grep -q '"complete": false' "$tmp/b/summary.json" && echo "ok: the first run's directory is its own, marked incomplete" || fail=1
# Inside a sweep's directory (a probe: `sweep --out SWEEP/runs/0000 --replace` emptied that run and
# wrote a sweep there): refused for a run and a sweep, the sweep's run left as it was.
printf 'base: %s\nseeds: [1, 2]\nset:\n  scenario.drones: 4\n  sim.duration_s: 1\n' "$cfg" > "$tmp/seeds.yaml"
want 0 "2 runs" sweep "$tmp/seeds.yaml" --out "$tmp/sw" --jobs 1
want 2 "inside the sweep directory $tmp/sw" run "$cfg" "${small[@]}" --out "$tmp/sw/runs/0000" --replace
want 2 "inside the sweep directory $tmp/sw" sweep "$tmp/seeds.yaml" --out "$tmp/sw/runs/0000" --replace
want 2 "inside the sweep directory $tmp/sw" run "$cfg" "${small[@]}" --out "$tmp/sw/runs/0000/../new"
# (the sweep itself, named with a trailing slash, is not inside itself)
want 0 "2 runs" sweep "$tmp/seeds.yaml" --out "$tmp/sw/" --resume
[ -s "$tmp/sw/runs/0000/summary.json" ] && [ ! -e "$tmp/sw/runs/0000/table.csv" ] &&
  echo "ok: the sweep's run is left as it was" || { echo "FAIL: the sweep's run 0000 was touched"; fail=1; }
exit $fail
