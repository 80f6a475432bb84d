# Shared by the distributed-run tests (sourced). Every run gets its own temp directory; the
# processes of a run are found by that directory on their command lines, so parallel tests never
# touch each other's processes.

# pids of our processes whose command line names directory $1 (the launcher and its children)
ours() { pgrep -f -- "$1" || true; }

# /dev/shm entries as a sorted list (Fast DDS SHM segments and ports would show here)
shm_list() { ls -1 /dev/shm 2>/dev/null | sort; }

# fails if any process of run dir $1 is alive, or /dev/shm holds an entry not in snapshot $2
assert_clean() {
  local left
  left=$(ours "$1")
  if [ -n "$left" ]; then
    echo "FAIL: processes left behind:"; ps -o pid,args -p $left; kill -9 $left 2>/dev/null; return 1
  fi
  local new
  new=$(comm -13 "$2" <(shm_list) | grep -E 'fastrtps|fastdds|fast_datasharing|sem\.' || true)
  if [ -n "$new" ]; then echo "FAIL: shared-memory segments left: $new"; return 1; fi
}

# compares two CSV files field by field: numbers within tolerance $3, everything else equal
csv_close() {
  awk -F, -v tol="$3" '
    NR == FNR { a[FNR] = $0; n = FNR; next }
    {
      if (!(FNR in a)) { print "extra line " FNR; bad = 1; exit }
      split(a[FNR], x, ","); m = split($0, y, ",")
      for (i = 1; i <= m; i++) {
        if (x[i] == y[i]) continue
        if (x[i] ~ /^-?[0-9.eE+-]+$/ && y[i] ~ /^-?[0-9.eE+-]+$/) {
          d = x[i] - y[i]; if (d < 0) d = -d
          if (d > worst) worst = d
          if (d <= tol) continue
        }
        print "line " FNR " field " i ": " x[i] " vs " y[i]; bad = 1; exit
      }
      lines = FNR
    }
    END { if (!bad && lines != n) { print "line count " n " vs " lines; bad = 1 }
          if (!bad) printf "csv_close: %d lines, largest difference %g\n", lines, worst
          exit bad }' "$1" "$2"
}

# the number in "key": value of a summary.json
json_number() { sed -n "s/.*\"$2\": \(-\{0,1\}[0-9.eE+-]*\).*/\1/p" "$1" | head -1; }

# waits until file $1 has more than $2 lines (up to $3 seconds)
wait_lines() {
  local i
  for i in $(seq 1 $(($3 * 10))); do
    [ -s "$1" ] && [ "$(wc -l < "$1")" -gt "$2" ] && return 0
    sleep 0.1
  done
  echo "FAIL: $1 did not reach $2 lines in $3 s"; return 1
}

# the EXIT trap of every test: kills what a failed test left (by pid) and removes the directory
cleanup() {
  local left
  left=$(ours "$1")
  [ -z "$left" ] || kill -9 $left 2>/dev/null || true
  rm -rf "$1"
}
