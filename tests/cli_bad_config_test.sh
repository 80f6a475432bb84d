#!/usr/bin/env bash
# Each class of bad input exits with code 2 before anything runs, with a message naming the key.
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect "message fragment" args...
  local want=$1; shift
  local out rc
  out=$("$bin" "$@" 2>&1); rc=$?
  if [ "$rc" -ne 2 ]; then echo "FAIL (exit $rc, want 2): $*"; echo "$out"; fail=1; return; fi
  if ! grep -qF -- "$want" <<<"$out"; then echo "FAIL (no '$want'): $*"; echo "$out"; fail=1; return; fi
  if [ -e "$tmp/out/summary.json" ]; then echo "FAIL (something ran): $*"; fail=1; fi
  echo "ok: $want"
}
cfg=$src/configs/oneonone.yaml
printf 'game:\n  horizon_s: 5\n  bogus_key: 1\n' > "$tmp/unknown.yaml"
printf 'game:\n  alpha: [1, 2]\n' > "$tmp/type.yaml"
printf 'game:\n  d0_m: .nan\n' > "$tmp/nan.yaml"
printf 'game:\n  horizon_s: -5\n' > "$tmp/neg.yaml"
printf 'game: {alpha: 1\n' > "$tmp/syntax.yaml"
expect "game.bogus_key" run "$tmp/unknown.yaml" --inprocess --out "$tmp/out"
expect "unknown.yaml:3" run "$tmp/unknown.yaml" --inprocess --out "$tmp/out"
expect "game.alpha" run "$tmp/type.yaml" --inprocess --out "$tmp/out"
expect "game.d0_m: expected a number, got NaN" run "$tmp/nan.yaml" --inprocess --out "$tmp/out"
expect "game.horizon_s: must be > 0" run "$tmp/neg.yaml" --inprocess --out "$tmp/out"
expect "YAML syntax error" run "$tmp/syntax.yaml" --inprocess --out "$tmp/out"
expect "cannot open the config file" run "$tmp/missing.yaml" --inprocess --out "$tmp/out"
expect "solver.relaxation: must be in (0, 1]" run "$cfg" --inprocess --out "$tmp/out" --set solver.relaxation=1.5
expect "solver.relaxation" run "$cfg" --inprocess --out "$tmp/out" --set solver.relaxation=0
expect "scenario.drones" run "$src/configs/headon.yaml" --inprocess --out "$tmp/out" --set scenario.drones=0
expect "game.beta0: expected a number, got NaN" run "$cfg" --inprocess --out "$tmp/out" --set game.beta0=.nan
expect "game.nokey" run "$cfg" --inprocess --out "$tmp/out" --set game.nokey=1
expect "scenario.min_separation_m" run "$src/configs/headon.yaml" --inprocess --out "$tmp/out" --set scenario.min_separation_m=2
expect "planner.algorithm: unknown algorithm 'orca2' (one of: game, constant_velocity)" run "$cfg" --inprocess --out "$tmp/out" --set planner.algorithm=orca2
expect "planner.algorithm" run "$cfg" --out "$tmp/out" --set planner.algorithm=orca2
expect "unknown option" run "$cfg" --inprocess --bogus
expect "unknown command" fly "$cfg"
exit $fail
