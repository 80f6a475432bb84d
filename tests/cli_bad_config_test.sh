#!/usr/bin/env bash
# Each class of bad input exits with code 2 before anything runs, with a message naming the key.
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect "message fragment" args...
  local want=$1; shift
  local out rc
  out=$(timeout 20 "$bin" "$@" 2>&1); rc=$?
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
# A closing quote missing (yaml-cpp read the rest of the file into the value: sim.duration_s was
# left at its default, and the run exited 0)
printf 'scenario:\n  name: oneonone\n  drones: 2\nswarm:\n  dds_profile: "configs/dds/loopback.xml\nsim:\n  duration_s: 3\n' > "$tmp/quote.yaml"
expect "game.bogus_key" run "$tmp/unknown.yaml" --inprocess --out "$tmp/out"
expect "unknown.yaml:3" run "$tmp/unknown.yaml" --inprocess --out "$tmp/out"
expect "game.alpha" run "$tmp/type.yaml" --inprocess --out "$tmp/out"
expect "game.d0_m: expected a number, got NaN" run "$tmp/nan.yaml" --inprocess --out "$tmp/out"
expect "game.horizon_s: must be > 0" run "$tmp/neg.yaml" --inprocess --out "$tmp/out"
expect "YAML syntax error" run "$tmp/syntax.yaml" --inprocess --out "$tmp/out"
expect "quote.yaml:5:16: a quoted value that does not end on its line" run "$tmp/quote.yaml" --inprocess --out "$tmp/out"
# Whole numbers in decimal (yaml-cpp read 010 as octal 8, 0x10 as 16)
expect "scenario.drones: expected a whole number (in decimal), got '010'" run "$src/configs/headon.yaml" --inprocess --out "$tmp/out" --set scenario.drones=010
expect "orca.max_neighbors: expected a whole number (in decimal), got '0x10'" run "$src/configs/headon.yaml" --inprocess --out "$tmp/out" --set orca.max_neighbors=0x10
# Plans are written at control instants only (0.25 s wrote every 0.3 s)
expect "monitor.plans_every_s: must be a whole multiple of control.period_s" run "$cfg" --inprocess --out "$tmp/out" --set monitor.plans_every_s=0.25
expect "cannot open the config file (No such file or directory)" run "$tmp/missing.yaml" --inprocess --out "$tmp/out"
# Unreadable (as another user than root, who reads anything): the reason is given.
if command -v setpriv > /dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups "$bin" --version > /dev/null 2>&1; then
  cp "$cfg" "$tmp/private.yaml"; chmod 600 "$tmp/private.yaml"; chmod 755 "$tmp"
  out=$(setpriv --reuid=65534 --regid=65534 --clear-groups "$bin" check "$tmp/private.yaml" 2>&1); rc=$?
  [ "$rc" -eq 2 ] && grep -qF "cannot open the config file (Permission denied)" <<<"$out" && echo "ok: an unreadable config names the reason" || { echo "FAIL: unreadable config: $rc $out"; fail=1; }
else
  echo "skip: an unreadable config (needs setpriv and a binary that user nobody may run)"
fi
expect "solver.relaxation: must be in (0, 1]" run "$cfg" --inprocess --out "$tmp/out" --set solver.relaxation=1.5
expect "solver.relaxation" run "$cfg" --inprocess --out "$tmp/out" --set solver.relaxation=0
expect "scenario.drones" run "$src/configs/headon.yaml" --inprocess --out "$tmp/out" --set scenario.drones=0
expect "game.beta0: expected a number, got NaN" run "$cfg" --inprocess --out "$tmp/out" --set game.beta0=.nan
expect "game.nokey" run "$cfg" --inprocess --out "$tmp/out" --set game.nokey=1
expect "scenario.min_separation_m" run "$src/configs/headon.yaml" --inprocess --out "$tmp/out" --set scenario.min_separation_m=2
expect "planner.algorithm: unknown algorithm 'orca2' (one of: game, constant_velocity, orca, social_force)" run "$cfg" --inprocess --out "$tmp/out" --set planner.algorithm=orca2
expect "planner.algorithm" run "$cfg" --out "$tmp/out" --set planner.algorithm=orca2
expect "swarm.dds_profile: $tmp: is a directory" run "$cfg" --out "$tmp/out" --set swarm.dds_profile="$tmp"
# An option given twice, or empty, was taken silently (the last one; an empty --out meant
# runs/NAME, an empty --times the default instants).
expect "--out is given twice" run "$cfg" --inprocess --out "$tmp/out" --out "$tmp/out2"
expect "--out needs a value, got ''" run "$cfg" --inprocess --out ""
expect "--shard is given twice" sweep "$src/configs/sweeps/demand.yaml" --check --shard 1/2 --shard 2/2
expect "--times needs a value, got ''" plot "$tmp" --times ""
# An option as another's value (`--out --replace` ran into a directory named --replace), and
# options a command has no use for, were taken silently.
expect "--out needs a value, got the option '--replace'" run "$cfg" --inprocess --out --replace
expect "--out is an option of run, sweep and merge" check "$cfg" --out "$tmp/out"
expect "--jobs is an option of sweep" plot "$tmp" --jobs 2
expect "--jobs is an option of sweep" run "$cfg" --inprocess --jobs 2
expect "--replace is an option of run, sweep and merge" view "$tmp" --replace
expect "--inprocess is an option of run" check "$cfg" --inprocess
expect "--shard is an option of sweep" run "$cfg" --inprocess --shard 1/2
expect "not a directory (a run or sweep directory is expected)" plot "$cfg"
# Inputs that would hang, do nothing or eat the machine: refused at once, with the key and bound.
quick() {  # quick "fragment" args...: like expect, and within 2 s
  local t0=$SECONDS
  expect "$@"
  [ $((SECONDS - t0)) -le 2 ] || { echo "FAIL (slow): $*"; fail=1; }
}
quick "monitor.checkpoint_every_s: must be at least control.period_s" run "$cfg" --inprocess --out "$tmp/out" --set monitor.checkpoint_every_s=1e-300
quick "monitor.flow_window_s: must be at least control.period_s" run "$cfg" --inprocess --out "$tmp/out" --set monitor.flow_window_s=1e-300
quick "sim.duration_s: the run is 1e+10 control periods" run "$cfg" --inprocess --out "$tmp/out" --set sim.duration_s=1e9
# (beyond 1e9 every number is refused as a mistake, before these bounds)
quick "sim.duration_s: must be > 0, <= 1e9" run "$cfg" --inprocess --out "$tmp/out" --set sim.duration_s=1e308
quick "game.horizon_s: the horizon is 1e+09 grid steps" run "$cfg" --inprocess --out "$tmp/out" --set game.horizon_s=1e8
quick "comm.delay_s: at most" run "$cfg" --inprocess --out "$tmp/out" --set comm.delay_s=1e9
quick "comm.jitter_s: at most" run "$cfg" --inprocess --out "$tmp/out" --set comm.jitter_s=1e9
quick "game.discount: game.discount x game.horizon_s" run "$cfg" --inprocess --out "$tmp/out" --set game.discount=1e8
quick "scenario.drones: drones x horizon points" run "$src/configs/headon.yaml" --inprocess --out "$tmp/out" --set scenario.drones=100000 --set game.horizon_s=100
# (about 100 GB and 4 GB of links: both passed the bounds before they were sized by memory)
quick "scenario.drones: drones x horizon points = 49599000" check "$src/configs/headon.yaml" --set scenario.drones=99000 --set game.horizon_s=50
quick "with the fault model on, drones^2 = 3.6e+07 links" check "$src/configs/headon.yaml" --set scenario.drones=6000 --set comm.loss=0.1
quick "and with comm.position_noise_m or velocity_noise_mps drones^2 x horizon" check "$src/configs/headon.yaml" \
  --set scenario.drones=2500 --set scenario.keep_density=true --set comm.loss=0.1 --set comm.position_noise_m=0.01
mkdir -p "$tmp/adir"
quick "is a directory, expected a config file" run "$tmp/adir" --inprocess --out "$tmp/out"
quick "is a directory, expected a sweep file" sweep "$tmp/adir" --out "$tmp/out"
mkfifo "$tmp/fifo.yaml"
quick "not a regular file, expected a config file" check "$tmp/fifo.yaml"
quick "not a regular file, expected a config file" check /dev/zero
printf 'solver:\n  max_iterations: 150\n  max_iterations: 3\n' > "$tmp/dupkey.yaml"
printf 'solver:\n  max_iterations: 150\nsolver:\n  tolerance: 1\n' > "$tmp/dupsection.yaml"
printf 'solver:\n  max_iterations: 150\n---\nsolver:\n  max_iterations: 3\n' > "$tmp/twodocs.yaml"
quick "dupkey.yaml:3:3: duplicate key 'max_iterations'" run "$tmp/dupkey.yaml" --inprocess --out "$tmp/out"
quick "dupsection.yaml:3:1: duplicate key 'solver'" run "$tmp/dupsection.yaml" --inprocess --out "$tmp/out"
quick "twodocs.yaml:3:1: a second YAML document" run "$tmp/twodocs.yaml" --inprocess --out "$tmp/out"
printf 'scenario:\n  name: %s\n' "$(head -c 1000000 /dev/zero | tr '\0' a)" > "$tmp/hugename.yaml"
out=$("$bin" run "$tmp/hugename.yaml" --inprocess --out "$tmp/out" 2>&1); rc=$?
[ "$rc" -eq 2 ] && [ "${#out}" -lt 400 ] && echo "ok: a 1 MB value gives a short message" ||
  { echo "FAIL: huge value: exit $rc, ${#out} characters"; fail=1; }
{ echo "base: $cfg"; echo "grid:"; for k in alpha beta0 beta1 d0_m d1_m v0_mps; do
  echo "  game.$k: [$(seq -s, 1 20)]"; done; } > "$tmp/hugegrid.yaml"
quick "the sweep has 6.4e+07 runs" sweep "$tmp/hugegrid.yaml" --out "$tmp/out"
printf 'base: %s\nseeds: [%s]\n' "$cfg" "$(seq -s, 1 200000)" > "$tmp/seeds.yaml"
quick "the sweep has 2e+05 runs" sweep "$tmp/seeds.yaml" --out "$tmp/out"
# A sweep whose runs would repeat or override each other silently: refused_sweep NAME BODY MESSAGE
# (BODY: the sweep file after its base line, printf escapes).
refused_sweep() {
  printf "base: %s\n$2" "$cfg" > "$tmp/$1.yaml"
  quick "$3" sweep "$tmp/$1.yaml" --out "$tmp/out"
}
refused_sweep dupseed 'seeds: [1, 2, 1]\n' "dupseed.yaml:2: seeds: 1 is listed twice"
refused_sweep dupvalue 'vary:\n  game.horizon_s: [2.5, 5, 2.5]\n' "vary.game.horizon_s: the value '2.5' is listed twice"
refused_sweep dupnumber 'vary:\n  game.horizon_s: [5, 2.5, 5.0]\n' "vary.game.horizon_s: the value '5.0' is listed twice"
refused_sweep dupseedtext 'vary:\n  scenario.seed: [010, 10]\n' "vary.scenario.seed: the value '10' is listed twice (as '010')"
refused_sweep dupzero 'grid:\n  game.beta0: [0, 1, -0.0]\n' "grid.game.beta0: the value '-0.0' is listed twice (as '0')"
refused_sweep quotedseed 'seeds: [1, "2"]\n' "quotedseed.yaml:2: seeds: expected whole numbers >= 0, got the quoted text \"2\""
refused_sweep dupbool 'vary:\n  scenario.keep_density: [true, yes]\n' "vary.scenario.keep_density: the value 'yes' is listed twice (as 'true')"
refused_sweep seedvary 'seeds: [1]\nvary:\n  scenario.seed: [1, 2, 3]\n' "scenario.seed is given in vary and in seeds"
refused_sweep gridvary 'grid:\n  game.horizon_s: [2.5, 5]\nvary:\n  game.horizon_s: [10]\n' "game.horizon_s is given in grid and in vary"
refused_sweep emptygrid 'grid: {}\n' "emptygrid.yaml:2: grid: no keys"
refused_sweep emptyvary 'vary: {}\n' "emptyvary.yaml:2: vary: no keys"
refused_sweep setcases 'set:\n  game.alpha: 2\ncases:\n  a: {game.alpha: 1}\n  b: {game.alpha: 3}\n' "game.alpha is given in set and in cases"
# A whole number not in decimal is refused in a sweep's run too (010 was read as octal 8, and
# [010, 10] made two runs; scenario.seed reads 010 as 10: refused above as a repeat).
printf 'base: %s\nvary:\n  solver.max_iterations: [010, 10]\n' "$cfg" > "$tmp/octal.yaml"
expect "solver.max_iterations: expected a whole number (in decimal), got '010'" sweep "$tmp/octal.yaml" --check
quick "--jobs expects a whole number in [1, 256], got '99999999999'" sweep "$src/configs/sweeps/table1.yaml" --out "$tmp/out" --jobs 99999999999
quick "--jobs expects a whole number in [1, 256], got '100000'" sweep "$src/configs/sweeps/table1.yaml" --out "$tmp/out" --jobs 100000
expect "orca.radius_m: must be > 0" run "$cfg" --inprocess --out "$tmp/out" --set planner.algorithm=orca --set orca.radius_m=0
expect "orca.max_neighbors" run "$cfg" --inprocess --out "$tmp/out" --set orca.max_neighbors=0
expect "social_force.anisotropy" run "$cfg" --inprocess --out "$tmp/out" --set social_force.anisotropy=1.5
expect "social_force.relaxation_time_s: expected a number, got NaN" run "$cfg" --inprocess --out "$tmp/out" --set social_force.relaxation_time_s=.nan
expect "unknown option" run "$cfg" --inprocess --bogus
expect "swarm.startup_timeout_s: must be >= 1, <= 1e6, got 0.001" run "$cfg" --out "$tmp/out" --set swarm.startup_timeout_s=0.001
# More planner processes than a domain's ports leave participant ids for (120 with Fast DDS's
# port mapping; 45 with a domain gain of 100): refused before anything starts, naming the key.
expect "118 planner processes are more DDS participants than one domain holds on one host (120 with the profile's port mapping" run "$src/configs/headon.yaml" --out "$tmp/out" --set scenario.drones=118
expect "set swarm.drones_per_process to 2 or more" run "$src/configs/headon.yaml" --out "$tmp/out" --set scenario.drones=118
sed 's|<builtin>|<port><domainIDGain>100</domainIDGain></port><builtin>|' "$(dirname "$bin")/../share/dronegame/dds/loopback.xml" > "$tmp/gain100.xml"
expect "(45 with the profile's port mapping" run "$src/configs/headon.yaml" --out "$tmp/out" --set scenario.drones=43 --set swarm.dds_profile="$tmp/gain100.xml"
expect "unknown command" fly "$cfg"
expect "unknown command 'fly'" fly  # alone: named as a command, not as a missing config file
expect "merge: missing the shard directories" merge --out "$tmp/out"
# A sweep file given as a run's config, and a run's config given as a sweep: said so.
expect "this looks like a sweep file: dronegame sweep" check "$src/configs/sweeps/table1.yaml"
expect "this looks like a run's config: dronegame run" sweep "$cfg" --out "$tmp/out"
# A scenario the config's values cannot make is named where its key was given.
printf 'scenario:\n  name: crossing\n  box_width_m: 20\n' > "$tmp/cw.yaml"
expect "cw.yaml:3:16: scenario.box_width_m: 20 m: the crossing groups' boxes would meet" check "$tmp/cw.yaml"
expect "--set scenario.box_width_m=21: scenario.box_width_m" run "$src/configs/crossing.yaml" --inprocess --out "$tmp/out" --set scenario.box_width_m=21
printf 'scenario:\n  drones: !!str 10\n' > "$tmp/tag.yaml"
expect "tag.yaml:2:11: a YAML tag (!!str) is not read" run "$tmp/tag.yaml" --inprocess --out "$tmp/out"
exit $fail
