#!/usr/bin/env bash
# Where a two-thread in-process run's loop thread spends its samples: inside the parallel loops
# (ParallelFor::Run) working or waiting for the other thread, or on serial work between them,
# by function; how busy the other solver thread is; and every thread's samples by the functions
# on their stacks (inclusive). perf (Debian linux-perf), call graphs by DWARF unwinding. The
# split in docs/performance.md ("Why 1000 drones gain less") is from it.
#
#   bash bench/thread_split.sh          # 1000 drones head-on, density kept, 10 s simulated
#   bash bench/thread_split.sh configs/headon.yaml --set scenario.drones=200
#   BIN=/path/to/other/dronegame bash bench/thread_split.sh ...
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-build/bin/dronegame}
command -v perf >/dev/null || { echo "thread_split.sh: perf not found (apt-get install linux-perf)" >&2; exit 2; }
config=${1:-configs/headon.yaml}
[ $# -gt 0 ] && shift
[ $# -eq 0 ] && set -- --set scenario.drones=1000 --set scenario.keep_density=true --set sim.duration_s=10
out=${OUT:-runs/bench/thread_split}
mkdir -p "$out"
perf record -q -F 300 --call-graph dwarf,8192 -o "$out/perf.data" -- \
  "$bin" run "$config" --inprocess --out "$out/run" --replace --set solver.threads=2 "$@" >"$out/run.log" 2>&1
perf script -i "$out/perf.data" -F tid,ip,sym 2>/dev/null | /usr/bin/python3 -c '
import collections, sys
per_tid = collections.defaultdict(list)
for block in sys.stdin.read().split("\n\n"):
    lines = [l.strip() for l in block.strip().split("\n") if l.strip()]
    if len(lines) < 2:
        continue
    frames = [l.split(" ", 1)[1] if " " in l else l for l in lines[1:]]
    per_tid[lines[0].split()[0]].append(frames)
total = sum(len(v) for v in per_tid.values())
# The loop thread runs RunInProcess; the solver worker runs ParallelFor::Work.
def has(frames, name):
    return any(name in f for f in frames)
loop = [t for t, v in per_tid.items() if sum(has(f, "RunInProcess") for f in v) > len(v) / 2]
worker = [t for t, v in per_tid.items() if sum(has(f, "ParallelFor::Work") for f in v) > len(v) / 2]
if not loop:
    sys.exit("thread_split.sh: no loop thread found in the profile")
samples = per_tid[loop[0]]
waiting, working, serial = 0, 0, collections.Counter()
wait_marks = ("sched_yield", "futex", "clock_gettime", "__schedule", "finish_task_switch")
for f in samples:
    if has(f, "ParallelFor::Run"):
        i = next(j for j, x in enumerate(f) if "ParallelFor::Run" in x)
        if i == 0 or any(m in x for x in f[:i] for m in wait_marks):
            waiting += 1
        else:
            working += 1
    else:
        dg = [x.split("(")[0] for x in f if "dronegame::" in x]
        serial[dg[0] if dg else f[0].split("(")[0]] += 1
n = len(samples)
print("loop thread: %d samples; in the parallel loops working %.1f%%, waiting %.1f%%; serial %.1f%%"
      % (n, 100.0 * working / n, 100.0 * waiting / n, 100.0 * sum(serial.values()) / n))
for t in worker:
    w = per_tid[t]
    idle = sum(1 for f in w if any(m in x for x in f[:4] for m in wait_marks))
    print("solver worker: %d samples (%.0f%% of the loop thread\x27s), of which spinning or waking %.1f%%"
          % (len(w), 100.0 * len(w) / n, 100.0 * idle / len(w)))
print("serial work by function (share of the loop thread):")
for name, c in serial.most_common(12):
    print("  %5.1f%%  %s" % (100.0 * c / n, name[:100]))
# Where all the CPU goes: samples of every thread with a frame of the function on their stack
# (each counted once per sample), for the project functions.
inclusive = collections.Counter()
for frames_list in per_tid.values():
    for f in frames_list:
        inclusive.update(set(x.split("(")[0] for x in f if "dronegame::" in x))
print("all threads, inclusive (share of all %d samples):" % total)
for name, c in inclusive.most_common(24):
    print("  %5.1f%%  %s" % (100.0 * c / total, name[:100]))
'
/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print('run: %.1f s wall (two solver threads, under perf)' % s['wall_time_s'])" "$out/run/summary.json"
