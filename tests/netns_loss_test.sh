#!/usr/bin/env bash
# A real network path: the world and the monitor in one network namespace, the planners in
# another, joined by a veth pair with addresses this test assigns (used only between the two
# ends). An nftables rule inside the planners' namespace drops 20% of the UDP packets they send
# to the other side. The run completes (the protocol repairs the best-effort control traffic:
# the world writes a message again while its answer has not come), and the loss the
# monitor measures on the best-effort plan feed (swarm.plan_feed on) matches the injected share.
# Needs root, ip and nft; skipped (exit 77) where namespaces cannot be made.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
bindir=$(dirname "$bin")
id=$$
a=dg-a-$id; b=dg-b-$id
net=10.$((200 + id % 50)).$((id / 50 % 250)).
tmp=$(mktemp -d)
pids=()
teardown() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  ip netns del "$a" 2>/dev/null || true
  ip netns del "$b" 2>/dev/null || true
  rm -rf "$tmp"
}
trap teardown EXIT
if ! ip netns add "$a" 2>/dev/null; then echo "skip: cannot create network namespaces"; exit 77; fi
ip netns add "$b"
ip link add "va$id" netns "$a" type veth peer name "vb$id" netns "$b"
ip -n "$a" addr add "${net}1/24" dev "va$id"; ip -n "$a" link set "va$id" up; ip -n "$a" link set lo up
ip -n "$b" addr add "${net}2/24" dev "vb$id"; ip -n "$b" link set "vb$id" up; ip -n "$b" link set lo up
# Fast DDS filters out interfaces that are not settled yet (IPv6 duplicate address detection):
# wait until neither end is tentative.
for _ in $(seq 1 50); do
  ip -n "$a" addr | grep -q tentative || ip -n "$b" addr | grep -q tentative || break
  sleep 0.1
done
ip netns exec "$b" nft -f - <<NFT
table inet dgloss {
  chain out {
    type filter hook output priority 0; policy accept;
    ip daddr ${net}1 meta l4proto udp numgen random mod 100 < 20 counter drop
  }
}
NFT
# Whatever either side sends to a multicast group (a DDS announcement, an IGMP join of a
# multicast socket) is counted: the profile is unicast only, so both counts must stay 0.
for ns in "$a" "$b"; do
  ip netns exec "$ns" nft -f - <<NFT
table ip dgmulticast {
  chain out {
    type filter hook output priority 0; policy accept;
    ip daddr 224.0.0.0/4 counter
  }
}
NFT
done

# The participant profile: the shipped two-host example (configs/dds/two-hosts.xml) with this
# test's addresses for its host A (the world, the monitor) and host B (the planners).
sed -e "s/10\.0\.0\.1/${net}1/g" -e "s/10\.0\.0\.2/${net}2/g" "$src/configs/dds/two-hosts.xml" > "$tmp/profile.xml"
grep -q "${net}1" "$tmp/profile.xml" && ! grep -q "10\.0\.0\." "$tmp/profile.xml" ||
  { echo "FAIL: configs/dds/two-hosts.xml no longer has the addresses 10.0.0.1 and 10.0.0.2 to replace"; exit 1; }
mkdir -p "$tmp/run"
"$bin" check "$src/configs/headon.yaml" --set scenario.drones=8 --set sim.duration_s=12 \
  --set swarm.rounds=1 --set swarm.planner_timeout_s=30 --set swarm.plan_feed=true > "$tmp/run/config.yaml"
common=(--config "$tmp/run/config.yaml" --domain 0 --profile "$tmp/profile.xml")
ip netns exec "$a" "$bindir/dronegame-monitor" "${common[@]}" --out "$tmp/run" > "$tmp/monitor.log" 2>&1 & pids+=($!)
ip netns exec "$a" "$bindir/dronegame-world" "${common[@]}" > "$tmp/world.log" 2>&1 & world=$!; pids+=($world)
for p in $(seq 0 7); do
  ip netns exec "$b" "$bindir/dronegame-planner" "${common[@]}" --process "$p" > "$tmp/planner-$p.log" 2>&1 & pids+=($!)
done
set +e; wait "$world"; rc=$?; set -e
for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
[ "$rc" -eq 0 ] || { echo "FAIL: world exited $rc"; tail -n 5 "$tmp"/*.log; exit 1; }
s="$tmp/run/summary.json"
grep -q '"complete": true' "$s" || { echo "FAIL: run incomplete"; cat "$s"; exit 1; }
dropped=$(ip netns exec "$b" nft list table inet dgloss | sed -n 's/.*counter packets \([0-9]*\).*/\1/p')
for ns in "$a" "$b"; do
  sent=$(ip netns exec "$ns" nft list table ip dgmulticast | sed -n 's/.*counter packets \([0-9]*\).*/\1/p')
  [ "$sent" = 0 ] || { echo "FAIL: $sent packets sent to multicast groups from namespace $ns (configs/dds/two-hosts.xml)"; ip -n "$ns" maddr show; exit 1; }
done
share=$(json_number "$s" plan_loss_share)
got=$(json_number "$s" plans_received); want=$(json_number "$s" plans_expected)
# 8 drones x 120 steps = 960 plan samples: sd of the share about 0.013
awk -v s="$share" 'BEGIN { exit !(s > 0.13 && s < 0.27) }' ||
  { echo "FAIL: measured plan loss $share ($got of $want), injected 0.2"; exit 1; }
[ "$dropped" -gt 0 ]
# Repaired control traffic: lost answers made the world write messages again (docs/distributed.md
# "Repairs"), and the trajectories are the in-process run's of the same config.
# The loss is on the planners' side: their answers are lost, and each planner answers the repeat
# of a message it answered before (a repeat that came after its answer went out).
resent=$(json_number "$s" negotiations_resent)
again=$(cat "$tmp"/planner-*.log | sed -n 's/.*dropped, \([0-9]*\) repeats answered again.*/\1/p' | awk '{ n += $1 } END { print n + 0 }')
[ "$resent" -gt 0 ] && [ "$again" -gt 0 ] ||
  { echo "FAIL: 20% of the planners' packets lost, $resent negotiations written again, $again answered again"; exit 1; }
"$bin" run "$tmp/run/config.yaml" --inprocess --out "$tmp/ref" > /dev/null 2>&1
cmp "$tmp/ref/trajectories.csv" "$tmp/run/trajectories.csv" || { echo "FAIL: trajectories differ from in-process"; exit 1; }
echo "ok: configs/dds/two-hosts.xml: no multicast sent; nftables dropped $dropped packets; $resent negotiations written again, $again answers repeated; monitor measured plan loss $share ($got of $want received), injected 0.2; run complete, trajectories as in-process"
