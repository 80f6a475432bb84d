#!/usr/bin/env bash
# Fast DDS's round trips alone (bench/dds_roundtrip.cc): one hub process and N answering
# processes on loopback, one sample each way per process and round, the hub waiting for every
# answer before the next round, as a negotiation round does, but with no protocol, checks or
# solver. What a distributed run cannot go below per round trip on this machine. Prints a
# Markdown table: for each N, the wall time of a round and the CPU a round trip costs (the hub's
# and the answering processes' together, per answering process), for negotiations carrying
# PREDICTIONS predictions of POINTS points and answers of one POINTS-point trajectory.
#   bash bench/dds_roundtrip.sh                 # N = 1 4 100, 20 predictions and 1 (the main
#                                               # job's first message of a period carries ~20)
#   PREDICTIONS="20" ROUNDS=1000 bash bench/dds_roundtrip.sh 4 100
# Environment: BIN_DIR (default build/bin), ROUNDS (measured rounds, default 2000), WARMUP
# (default 200), PREDICTIONS (default "1 20"), POINTS (default 51: a 5 s horizon at 0.1 s),
# OUT (default runs/bench/dds_roundtrip).
set -euo pipefail
cd "$(dirname "$0")/.."
. tests/dist_lib.sh  # free_domain
bin=${BIN_DIR:-build/bin}/dds_roundtrip
out=${OUT:-runs/bench/dds_roundtrip}
rounds=${ROUNDS:-2000}
warmup=${WARMUP:-200}
points=${POINTS:-51}
profile=$(pwd)/configs/dds/loopback.xml
[ -x "$bin" ] || { echo "dds_roundtrip.sh: no $bin (cmake --build build --target dds_roundtrip)" >&2; exit 2; }
counts=("$@"); [ ${#counts[@]} -eq 0 ] && counts=(1 4 100)
mkdir -p "$out"
pids=()
stop_all() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done; pids=(); }
trap stop_all EXIT
# (a domain below the kernel's ephemeral ports, as the launcher's `auto` takes them, under the
# same locks: never one a run or test holds)
domain=$(free_domain 100 1)
for n in "${counts[@]}"; do
  # (answering process i is participant id 3 + i; a domain's ports hold ids up to 119)
  [ "$n" -ge 1 ] && [ "$n" -le 110 ] || { echo "dds_roundtrip.sh: 1 to 110 answering processes, not $n" >&2; exit 2; }
done
exec 9>"/tmp/dronegame-dds-domain-$domain.lock"
flock -n 9 || { echo "dds_roundtrip.sh: domain $domain taken meanwhile" >&2; exit 1; }
echo "Fast DDS $(dpkg-query -W -f='${Version}' libfastrtps2.9 2>/dev/null || echo '?'), loopback, the control topics' QoS; $(nproc) cores; $rounds rounds after $warmup; $points-point predictions"
echo
echo "| answering processes | predictions per request | round [us] | CPU per round trip, all processes [us] | of which the hub [us] | same per sample [us] | requests written again |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
for preds in ${PREDICTIONS:-1 20}; do
  for n in "${counts[@]}"; do
    log=$out/n${n}_p${preds}
    rm -f "$log".*
    "$bin" hub "$domain" "$profile" "$n" "$rounds" "$warmup" "$preds" "$points" >"$log.hub" 2>&1 &
    hub=$!; pids=("$hub")
    wait_peer_ready "$log.hub" >&2
    for i in $(seq 0 $((n - 1))); do
      "$bin" answer "$domain" "$profile" "$i" "$warmup" "$points" >"$log.answer$i" 2>&1 &
      pids+=("$!")
    done
    rc=0; wait "$hub" || rc=$?
    # (a hub that failed sent no end: its answering processes are stopped, not waited for)
    if [ "$rc" -ne 0 ]; then stop_all; echo "| $n | $preds | failed: see $log.* |"; continue; fi
    for p in "${pids[@]:1}"; do wait "$p" 2>/dev/null || rc=1; done
    pids=()
    if [ "$rc" -ne 0 ]; then echo "| $n | $preds | an answering process failed: see $log.* |"; continue; fi
    cat "$log".answer[0-9]* > "$log.answers"
    /usr/bin/env python3 - "$log.hub" "$log.answers" "$n" "$preds" <<'PY'
import sys
hub = open(sys.argv[1]).read().split()
f = dict(zip(hub[::2], hub[1::2]))
rounds, n, preds = int(f["rounds"]), int(sys.argv[3]), sys.argv[4]
wall, hub_cpu = float(f["wall_s"]), float(f["cpu_s"])
answers = [l.split() for l in open(sys.argv[2]) if l.startswith("answer ")]
cpu = hub_cpu + sum(float(a[a.index("cpu_s") + 1]) for a in answers)
trips = rounds * n
answered = sum(int(a[a.index("answered") + 1]) for a in answers)
if len(answers) != n or answered < trips:
    sys.exit(f"dds_roundtrip.sh: {len(answers)} of {n} answering processes reported, {answered} of {trips} answers")
print(f"| {n} | {preds} | {1e6 * wall / rounds:.0f} | {1e6 * cpu / trips:.0f} | {1e6 * hub_cpu / trips:.0f} | "
      f"{1e6 * cpu / trips / 2:.0f} | {f['resent']} |")
PY
  done
done
