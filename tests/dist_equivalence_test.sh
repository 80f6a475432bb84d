#!/usr/bin/env bash
# Exact mode (swarm.rounds: exact, one negotiation round per joint solver iteration) over real
# processes and Fast DDS writes the in-process run's trajectories, solver decisions, analytics
# (time series, flow windows, crossings, events, per-drone figures) and planned trajectories byte
# for byte: the one-on-one case and a 10-drone head-on group, with one and three drones per process,
# a 40-drone crossing whose sweeps a gap check resumes, and the toy second planning algorithm.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
check() {
  local name=$1 config=$2; shift 2
  "$bin" run "$config" --inprocess --out "$tmp/$name.ref" --set swarm.rounds=exact "$@" > "$tmp/$name.ref.log" 2>&1
  "$bin" run "$config" --out "$tmp/$name.dist" --set swarm.rounds=exact "$@" > "$tmp/$name.log" 2>&1 ||
    { echo "FAIL: $name distributed run exited $?"; cat "$tmp/$name.log"; tail -n 5 "$tmp/$name.dist"/logs/*; exit 1; }
  grep -q '"complete": true' "$tmp/$name.dist/summary.json"
  grep -q '"mode": "distributed"' "$tmp/$name.dist/summary.json"
  # The world made its endpoints after discovering every member (world_main.cc), not at the bound.
  grep -q "^world: all [0-9]* members discovered after" "$tmp/$name.dist/logs/world.log" ||
    { echo "FAIL: $name: the world did not discover every member before making its endpoints"; cat "$tmp/$name.dist/logs/world.log"; exit 1; }
  same_bytes "$tmp/$name.ref/trajectories.csv" "$tmp/$name.dist/trajectories.csv" "$name trajectories.csv"
  # The joint solve made the same decisions: iterations, attempts, residuals, gaps per step (every
  # column but the wall-clock ones: solve_s, max_drone_solve_s, mean_drone_solve_s).
  same_bytes <(cut -d, -f1-8,10-11,14- "$tmp/$name.ref/solver.csv") <(cut -d, -f1-8,10-11,14- "$tmp/$name.dist/solver.csv") "$name solver.csv"
  # The monitor's analytics from the world's frames equal the in-process run's (docs/outputs.md).
  /usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/$name.dist" > /dev/null
  local f
  for f in timeseries.csv flow.csv crossings.csv events.csv obstacle_events.csv drones.csv plans.csv; do
    same_bytes "$tmp/$name.ref/$f" "$tmp/$name.dist/$f" "$name $f"
  done
  echo "ok: $name distributed == in-process"
}
check oneonone "$src/configs/oneonone.yaml" --set sim.duration_s=4
check headon10 "$src/configs/headon.yaml" --set scenario.drones=10 --set sim.duration_s=6
# The summary's fault-model counters are the same too, also with the model off (zero, a link
# class per ordered pair of groups).
/usr/bin/python3 -c 'import json, sys
a, b = (json.load(open(p))["comm"] for p in sys.argv[1:])
sys.exit(0 if a == b and len(a["by_link_class"]) == 4 else 1)' "$tmp/headon10.ref/summary.json" "$tmp/headon10.dist/summary.json" ||
  { echo "FAIL: summary.json comm differs in-process and distributed"; exit 1; }
# several agents per planner process (4 processes of 3, 3, 3, 1): still each its own agent
check headon10x3 "$src/configs/headon.yaml" --set scenario.drones=10 --set sim.duration_s=6 \
  --set swarm.drones_per_process=3
# ... whose answers come in one sample per process and round (msg::Trajectories), with the
# commands the stop would bring made ahead (Negotiation.commit_ahead): every stop but the last
# period's needs no message (stops_folded), and the last one's commands come in one sample per
# process (msg::Commands).
s=$tmp/headon10x3.dist/summary.json
periods=$(($(json_number "$s" frames) - 1))
[ "$(json_number "$s" commands_to_world)" -eq $((10 * periods)) ] &&
  [ "$(json_number "$s" command_samples)" -eq 4 ] &&
  [ "$(json_number "$s" stops_folded)" -eq $((4 * (periods - 1))) ] &&
  [ "$(json_number "$s" trajectory_samples)" -gt 0 ] &&
  [ "$(json_number "$s" trajectory_samples)" -lt "$(json_number "$s" trajectories_to_world)" ] ||
  { echo "FAIL: not one sample per planner process and message, or stops not folded:"; grep -A 14 deliveries "$s"; exit 1; }
# (These counts hold while every period of this run ends within its sweeps' budget, as it does.)
# With the plan feed on, each planner process writes its plans of every period, those of a stop
# folded into its answers when it adopts them (at the next period's first message).
check feed10x3 "$src/configs/headon.yaml" --set scenario.drones=10 --set sim.duration_s=6 \
  --set swarm.drones_per_process=3 --set swarm.plan_feed=true
s=$tmp/feed10x3.dist/summary.json
feeds=$(cat "$tmp"/feed10x3.dist/logs/planner-*.log | sed -n 's/.*; \([0-9]*\) plan feed samples written.*/\1/p' | awk '{ n += $1 } END { print n + 0 }')
received=$(json_number "$s" plans_received)
expected=$(json_number "$s" plans_expected)
[ "$feeds" -eq $((4 * periods)) ] && [ "$expected" -eq $((10 * periods)) ] && [ $((10 * received)) -ge $((9 * expected)) ] ||
  { echo "FAIL: plan feed with stops folded: $feeds samples written, $received of $expected plans received"; exit 1; }
echo "ok: the plan feed with stops folded ($feeds samples written, $received of $expected plans received)"
# With the sweeps' budget spent in some periods, their stops measure the Nash gaps (the lists go
# with the stop): those are sent, the commands made ahead in them dropped, and the files are the
# same.
check budget10x3 "$src/configs/headon.yaml" --set scenario.drones=10 --set sim.duration_s=6 \
  --set swarm.drones_per_process=3 --set solver.max_sweeps=2
s=$tmp/budget10x3.dist/summary.json
folded=$(json_number "$s" stops_folded)
[ "$folded" -gt 0 ] && [ "$folded" -lt $((4 * (periods - 1))) ] &&
  [ "$(json_number "$s" command_samples)" -gt 4 ] ||
  { echo "FAIL: with the budget spent in some periods, $folded stops folded:"; grep -A 14 deliveries "$s"; exit 1; }
echo "ok: stops folded into the answers where they ask for nothing more ($folded of $((4 * periods)) with the budget spent in some periods)"
# The plan feed is off by default (swarm.plan_feed): no feed figures, and no feed sample written
# by any planner process (each says how many at its end).
grep -q '"plans_received": null' "$s" && grep -q '"plan_loss_share": null' "$s" ||
  { echo "FAIL: the plan feed's figures with the feed off:"; grep -A 20 deliveries "$s"; exit 1; }
feeds=$(cat "$tmp"/headon10x3.dist/logs/planner-*.log | sed -n 's/.*; \([0-9]*\) plan feed samples written.*/\1/p')
[ "$(echo "$feeds" | wc -l)" -eq 4 ] && [ "$(echo "$feeds" | sort -u)" = "0" ] ||
  { echo "FAIL: plan feed samples written with the feed off: $feeds"; exit 1; }
# The control topics are best effort and the protocol repairs them (docs/distributed.md
# "Repairs"): with a planner knob that loses the first copy of every 20th message and the first
# answer of every 20th other one (DRONEGAME_TEST_LOSE_EVERY=10), the world writes those messages
# again, the planners answer, and the files are the same, the delivery counts of dds.csv too
# (repeats are counted apart).
DRONEGAME_TEST_LOSE_EVERY=10 check lossy10x3 "$src/configs/headon.yaml" --set scenario.drones=10 \
  --set sim.duration_s=6 --set swarm.drones_per_process=3
cmp "$tmp/headon10x3.dist/dds.csv" "$tmp/lossy10x3.dist/dds.csv" ||
  { echo "FAIL: repaired losses changed the delivery counts"; exit 1; }
s=$tmp/lossy10x3.dist/summary.json
resent=$(json_number "$s" negotiations_resent)
repeated=$(cat "$tmp"/lossy10x3.dist/logs/planner-*.log | sed -n 's/.*dropped, \([0-9]*\) repeats answered again.*/\1/p' | awk '{ n += $1 } END { print n + 0 }')
messages=$(json_number "$s" negotiation_messages)
# (each process loses about one in twenty of its messages each way; each loss takes a repeat)
[ "$resent" -ge $((messages / 20)) ] && [ "$repeated" -ge $((messages / 40)) ] ||
  { echo "FAIL: $messages messages, $resent written again, $repeated answered again"; exit 1; }
echo "ok: lost messages and answers repaired ($resent of $messages messages written again, $repeated answered again), same files"
# Each planner process begins the next period at the stop, and the world sends no begin when the
# states it began from are exactly the world's (dds/planner_pool.h BegunAtStop). One that begins
# one ulp off at step 20 (a test knob of the planner) gets a begin for step 21, to every process
# (4 more negotiations, 10 more trajectories), and the files are the same.
DRONEGAME_TEST_SKEW_BEGIN_AT_STEP=20 check rebegin10x3 "$src/configs/headon.yaml" --set scenario.drones=10 \
  --set sim.duration_s=6 --set swarm.drones_per_process=3
awk -F, 'NR == FNR { neg[$1] = $5; traj[$1] = $3; next }
         FNR > 1 { want_neg = neg[$1] + ($1 == 21 ? 4 : 0); want_traj = traj[$1] + ($1 == 21 ? 10 : 0)
                   if ($5 != want_neg || $3 != want_traj) { print "FAIL: step " $1 ": " $5 " negotiations, " $3 " trajectories; want " want_neg ", " want_traj; bad = 1 } }
         END { exit bad }' "$tmp/headon10x3.dist/dds.csv" "$tmp/rebegin10x3.dist/dds.csv"
echo "ok: a planner that began off the world's state got a begin, same files"
# A gap check above tolerance resumes the sweeps (at least one step does: step 103 of this
# crossing, the only one with this build; resumes are rare since the cutoff is continuous, and
# the 40-drone crossing with beta0 = 100 that this test ran before resumes no more) in both
# modes, with the same files.
check resume200x20 "$src/configs/crossing.yaml" --set scenario.drones=200 --set game.d0_m=0.05 \
  --set game.proximity_gradient=as_written --set solver.method=newton --set sim.duration_s=11 \
  --set swarm.drones_per_process=20
for d in ref dist; do
  [ "$(json_number "$tmp/resume200x20.$d/summary.json" resumed_steps)" -ge 1 ] ||
    { echo "FAIL: no step of resume200x20.$d resumed its sweeps"; exit 1; }
done
# (the gaps, sweeps, colours and resumes of every step too)
same_bytes <(cut -d, -f14-19 "$tmp/resume200x20.ref/solver.csv") <(cut -d, -f14-19 "$tmp/resume200x20.dist/solver.csv") "resume200x20 solver.csv"
echo "ok: resumed sweeps, distributed == in-process"
# The planner seam: a second algorithm (the toy constant_velocity, core/planners/) runs through the
# same control loop in-process and over DDS with nothing else changed.
check toy10x3 "$src/configs/headon.yaml" --set scenario.drones=10 --set sim.duration_s=6 \
  --set swarm.drones_per_process=3 --set planner.algorithm=constant_velocity
# The baselines (core/planners/orca, social_force): the same files in-process and distributed.
check orca10x3 "$src/configs/headon.yaml" --set scenario.drones=10 --set sim.duration_s=6 \
  --set swarm.drones_per_process=3 --set planner.algorithm=orca
# ... also under communication faults (stale neighbours are relayed as shifted committed plans,
# live ones as states).
check orcafaults "$src/configs/headon.yaml" --set scenario.drones=10 --set sim.duration_s=6 \
  --set swarm.drones_per_process=3 --set planner.algorithm=orca --set comm.loss=0.2 --set comm.delay_s=0.3
check sf10 "$src/configs/bottleneck.yaml" --set scenario.drones=10 --set sim.duration_s=6 \
  --set planner.algorithm=social_force
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: nothing left running, no shared memory left"
