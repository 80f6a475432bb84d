#!/usr/bin/env bash
# The communication fault model over real processes: with the same faults and seed, distributed
# runs write the in-process trajectories and each other's; a perfect network through the fault
# model's code path is the fault-free run; comm.loss 0.2 on 20 drones drops 0.2 of the messages
# as the monitor measures it; a silent planner is predicted by the others and the run completes;
# bad fault configs exit 2 naming the key.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
cfg="$src/configs/headon.yaml"
base=(--set scenario.drones=20 --set sim.duration_s=10)
faults=(--set comm.loss=0.2 --set comm.delay_s=0.05 --set comm.jitter_s=0.1
        --set comm.jitter_distribution=exponential --set comm.position_noise_m=0.02
        --set comm.silent=4@2-6 --set comm.crash=11@7 --set comm.max_age_s=0.5)
run() { local out=$1; shift; "$bin" run "$cfg" --out "$tmp/$out" "${base[@]}" "$@" > "$tmp/$out.log" 2>&1 ||
  { echo "FAIL: run $out exited $?"; cat "$tmp/$out.log"; exit 1; }; }

run ref --inprocess "${faults[@]}"
run d1 "${faults[@]}"
run d2 "${faults[@]}"
cmp "$tmp/d1/trajectories.csv" "$tmp/d2/trajectories.csv" || { echo "FAIL: two distributed runs differ"; exit 1; }
same_bytes "$tmp/ref/trajectories.csv" "$tmp/d1/trajectories.csv" "trajectories.csv"
# The per-period fault-model log is the same from the in-process loop and from the world's frames.
cmp "$tmp/ref/comm.csv" "$tmp/d1/comm.csv" || { echo "FAIL: comm.csv differs between in-process and distributed"; exit 1; }
echo "ok: same faults, same seed: distributed runs identical, and equal to in-process"
grep -q '"reason": "crash (comm.crash)"' "$tmp/d1/summary.json" || { echo "FAIL: crash not recorded"; exit 1; }

# A perfect network through the fault model (range beyond the scenario): the fault-free run.
run free
run perfect --set comm.range_m=1e6 --set comm.loss=0 --set comm.delay_s=0
cmp "$tmp/free/trajectories.csv" "$tmp/perfect/trajectories.csv" || { echo "FAIL: loss 0, delay 0 differs from fault-free"; exit 1; }
grep -q '"active": true' "$tmp/perfect/summary.json"
echo "ok: loss 0 and delay 0 reproduce the fault-free run exactly"

# comm.loss 0.2: the measured drop share (20 x 19 links x 100 steps = 38000 messages, sd 0.002)
run loss --set comm.loss=0.2
share=$(json_number "$tmp/loss/summary.json" dropped_share)
awk -v s="$share" 'BEGIN { exit !(s > 0.19 && s < 0.21) }' || { echo "FAIL: dropped_share $share"; exit 1; }
grep -q '"complete": true' "$tmp/loss/summary.json"
echo "ok: comm.loss 0.2 -> measured dropped_share $share, run complete"

# A planner silent from 2 s to 6 s: the others predict it from its last messages and state.
run silent --set comm.silent=5@2-6 --set comm.max_age_s=0.5
grep -q '"complete": true' "$tmp/silent/summary.json"
cv=$(json_number "$tmp/silent/summary.json" uses_constant_velocity)
silenced=$(json_number "$tmp/silent/summary.json" silenced)
[ "$cv" -gt 0 ] && [ "$silenced" -eq $((19 * 40)) ] || { echo "FAIL: silenced $silenced, constant-velocity uses $cv"; exit 1; }
echo "ok: drone 5 silent 2-6 s: $silenced messages not sent, $cv constant-velocity predictions, run complete"

# Bad fault configs: exit 2, the key named, nothing started.
for bad in "comm.loss=1.2:comm.loss" "comm.delay_s=-0.1:comm.delay_s" \
           "comm.jitter_distribution=cauchy:comm.jitter_distribution" "comm.silent=99@1-2:comm.silent"; do
  set +e; "$bin" run "$cfg" --out "$tmp/bad" "${base[@]}" --set "${bad%%:*}" > "$tmp/bad.log" 2>&1; rc=$?; set -e
  [ "$rc" -eq 2 ] && grep -q "${bad##*:}" "$tmp/bad.log" || { echo "FAIL: ${bad%%:*} exited $rc"; cat "$tmp/bad.log"; exit 1; }
done
echo "ok: bad fault configs exit 2 naming the key"
