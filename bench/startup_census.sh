#!/usr/bin/env bash
# Where a distributed run's startup traffic goes: a packet capture of the loopback around one
# short run (the head-on scenario, N planner processes of one drone each, 0.2 s simulated, so
# that the capture is mostly the startup), then bench/rtps_census.py's census of it, and the
# kernel's receive-buffer drops (nstat) and the run's startup (summary.json).
#   bash bench/startup_census.sh [N]        (default 100)
# Environment: BIN (default build/bin/dronegame), OUT (default runs/bench_startup_census);
# extra arguments after N go to `dronegame run` (e.g. --set swarm.domain=7). Needs tcpdump and
# the right to capture on lo (root); the capture (OUT/startup.pcap, whole datagrams)
# stays for a closer look. docs/performance.md, "The startup's heartbeat storm", used it.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-build/bin/dronegame}
out=${OUT:-runs/bench_startup_census}
n=${1:-100}
[ $# -gt 0 ] && shift
case "$n" in ''|*[!0-9]*) echo "startup_census: N must be a whole number, not '$n'" >&2; exit 2 ;; esac
command -v tcpdump >/dev/null || { echo "startup_census: tcpdump is not installed (apt-get install tcpdump)" >&2; exit 2; }
command -v nstat >/dev/null || { echo "startup_census: nstat is not installed (apt-get install iproute2)" >&2; exit 2; }
mkdir -p "$out"
capture_pid=
stop_capture() { if [ -n "$capture_pid" ]; then kill "$capture_pid" 2>/dev/null || true; wait "$capture_pid" 2>/dev/null || true; capture_pid=; fi; }
trap stop_capture EXIT
tcpdump -i lo -s 0 -w "$out/startup.pcap" udp 2>"$out/tcpdump.log" &
capture_pid=$!
# tcpdump says "listening on lo" once it captures.
for _ in $(seq 50); do grep -q "listening on" "$out/tcpdump.log" && break; sleep 0.1; done
grep -q "listening on" "$out/tcpdump.log" || { cat "$out/tcpdump.log" >&2; echo "startup_census: tcpdump did not start" >&2; exit 1; }
nstat -n >/dev/null
rc=0
$bin run configs/headon.yaml --out "$out/run" --replace --set scenario.drones="$n" \
  --set sim.duration_s=0.2 "$@" >"$out/run.log" 2>&1 || rc=$?
drops=$(nstat -z UdpRcvbufErrors | awk '$1 == "UdpRcvbufErrors" {print $2}')
sleep 0.5
stop_capture
if [ "$rc" -ne 0 ]; then
  tail -5 "$out/run.log" >&2
  echo "startup_census: the run failed (exit $rc); its log: $out/run.log" >&2
  exit 1
fi
startup=$(/usr/bin/env python3 -c "import json,sys; print('%.2f' % json.load(open(sys.argv[1]))['distributed']['startup_s'])" "$out/run/summary.json")
echo "$n planner processes: startup $startup s, $drops datagrams dropped for full receive buffers (nstat UdpRcvbufErrors, the whole host)"
echo
/usr/bin/env python3 bench/rtps_census.py "$out/startup.pcap" "$out/run"
