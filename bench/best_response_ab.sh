#!/usr/bin/env bash
# One drone's best response, two builds side by side: the Newton cases of best_response_bench
# (a cold solve, and a warm one a control step on, against 20 neighbours), each build's fastest
# of REPS repetitions (CPU time), the builds alternated ABBA for ROUNDS rounds. The fastest
# repetition is what the other jobs on this shared machine disturb least (the median moves by
# 20-40% from run to run).
#
#   BEFORE=/tmp/old/build/bin bash bench/best_response_ab.sh      # build/bin against another
#   REPS=20 ROUNDS=3 BEFORE=... bash bench/best_response_ab.sh
#   BEFORE=none ROUNDS=1 bash bench/best_response_ab.sh          # this build alone (the machine's
#                                                                 # speed now: solver_compare.sh)
# BIN / BEFORE: bin directories holding best_response_bench (not the dronegame binary, as for
# bench/cpu_ab.sh and bench/instructions.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath -m "${BIN:-build/bin}")
[ -n "${BEFORE:-}" ] || { echo "best_response_ab.sh: set BEFORE to the other build's bin directory (or none)" >&2; exit 2; }
builds=("$bin")
if [ "$BEFORE" != none ]; then
  before=$(realpath -m "$BEFORE")
  builds+=("$before")
fi
reps=${REPS:-12}
rounds=${ROUNDS:-3}
for b in "${builds[@]}"; do
  [ -x "$b/best_response_bench" ] || { echo "best_response_ab.sh: no $b/best_response_bench" >&2; exit 2; }
done
table=$(mktemp)
errlog=$(mktemp)
trap 'rm -f "$table" "$errlog"' EXIT
echo "| round | build | cold newton best response [us CPU] | warm [us CPU] |"
echo "| --- | --- | --- | --- |"
for round in $(seq "$rounds"); do
  order=("${builds[@]}")
  [ $((round % 2)) = 0 ] && [ ${#builds[@]} -eq 2 ] && order=("$before" "$bin")
  for b in "${order[@]}"; do
    "$b/best_response_bench" --benchmark_filter='BM_NewtonBestResponse' --benchmark_repetitions="$reps" \
      --benchmark_min_time=0.05 --benchmark_format=csv 2>>"$errlog" |
      /usr/bin/python3 -c '
import csv, sys
best = {}
for row in csv.reader(sys.stdin):
    if not row or not row[0].startswith("BM_NewtonBestResponse") or "_" in row[0][len("BM_NewtonBestResponse"):]:
        continue
    name = row[0][len("BM_NewtonBestResponse"):]
    assert row[4] == "us", row
    best[name] = min(best.get(name, float("inf")), float(row[3]))
if set(best) != {"Cold", "Warm"}:
    sys.exit("best_response_ab.sh: %s gave no Cold and Warm Newton cases" % sys.argv[2])
print("| %s | %s | %.1f | %.1f |" % (sys.argv[1], sys.argv[2], best["Cold"], best["Warm"]))
' "$round" "$b" | tee -a "$table" || { cat "$errlog" >&2; exit 1; }
  done
done
echo
echo "fastest of all rounds:"
for b in "${builds[@]}"; do
  awk -F' [|] ' -v b="$b" '$2 == b { c = (c == "" || $3 + 0 < c) ? $3 + 0 : c; w = (w == "" || $4 + 0 < w) ? $4 + 0 : w }
    END { printf "  %s: cold %s us, warm %s us\n", b, c, w }' "$table"
done
