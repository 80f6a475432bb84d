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

# fails unless files $1 and $2 are byte for byte the same (the README's promise for a run in-process
# and distributed), naming the first lines that differ; label $3 for the message. A tolerance
# would pass a difference in the last bits, "1.0" against "1" or a dropped column.
# (Either may be a process substitution: both are read once, into files.)
same_bytes() {
  local a b rc=0
  a=$(mktemp); b=$(mktemp)
  if ! cat "$1" > "$a" || ! cat "$2" > "$b" || [ ! -s "$a" ]; then
    # (an empty input, a missing file or too few columns: nothing compared is no sameness)
    echo "FAIL: ${3:-$1}: a side could not be read or is empty"
    rc=1
  elif cmp -s "$a" "$b"; then
    echo "same bytes: ${3:-$1}"
  else
    echo "FAIL: ${3:-$1} differs in-process and distributed; first differing lines:"
    diff "$a" "$b" | head -n 6
    rc=1
  fi
  rm -f "$a" "$b"
  return $rc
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

# fails unless run dir $2 has the files of run dir $1 byte for byte (and is a valid run dir)
same_run_files() {
  local f
  for f in trajectories.csv timeseries.csv crossings.csv events.csv flow.csv drones.csv plans.csv; do
    cmp "$1/$f" "$2/$f" || { echo "FAIL: $2/$f differs from $1/$f"; return 1; }
  done
  /usr/bin/python3 "$src/tests/check_run_dir.py" "$2" > /dev/null
}

# prints a DDS domain no dronegame run holds now (its launcher lock is free), searched from $1 to
# $2 (tests that start peers before their run take 60..79 and 100..80, processes started by hand
# 59..50 with hold_domain: below 101, whose ports would lie in the kernel's ephemeral range)
free_domain() {
  local d
  for d in $(seq "$1" $(($1 < $2 ? 1 : -1)) "$2"); do
    if flock -n "/tmp/dronegame-dds-domain-$d.lock" true 2>/dev/null; then echo "$d"; return 0; fi
  done
  echo "FAIL: no free domain in $1..$2" >&2; return 1
}

# takes a DDS domain free in $1..$2 for processes started by hand, which take no lock (two tests
# running at once had chosen the same one and mixed), and holds its lock on fd 8 until the test's
# shell ends or it is called again; sets held_domain. (Not in $(...): the lock would go with it.)
hold_domain() {
  local d
  for d in $(seq "$1" $(($1 < $2 ? 1 : -1)) "$2"); do
    exec 8>"/tmp/dronegame-dds-domain-$d.lock"
    if flock -n 8; then held_domain=$d; return 0; fi
  done
  exec 8>&-
  echo "FAIL: no free domain in $1..$2" >&2; return 1
}

# the DDS domain a run took, from the launcher's log $1 ("DDS domain D -> DIR")
run_domain() { sed -n 's/.*DDS domain \([0-9]*\) ->.*/\1/p' "$1" | head -1; }

# waits until the log $1 of a peer (tests/cyclone_peer.c, tests/rogue_participant.cc) says `ready`
wait_peer_ready() {
  local i
  for i in $(seq 1 100); do grep -q '^ready' "$1" 2>/dev/null && return 0; sleep 0.1; done
  echo "FAIL: the peer whose log is $1 did not start"; cat "$1"; return 1
}

# fails unless run $1 (pid) is still going once a late peer is ready, and its trajectories.csv
# ($2) then grows by $3 lines: the peer took part while the run ran, not after it
still_running_with_peer() {
  local lines
  lines=$(wc -l < "$2")
  kill -0 "$1" 2>/dev/null || { echo "FAIL: the run was over before the late peer was ready"; return 1; }
  wait_lines "$2" $((lines + $3)) 60 || { echo "FAIL: the run made no progress while the peer ran"; return 1; }
}

# pids of foreign peers (tests/cyclone_peer.c, ...) a test started: the EXIT trap
# `cleanup_with_peers DIR` stops them, then cleans up as cleanup does
peers=()
cleanup_with_peers() {
  local p
  for p in "${peers[@]}"; do kill "$p" 2>/dev/null || true; done
  cleanup "$1"
}

# A copy of the build in DIR/inst whose dronegame-ROLE (planner, world or monitor; default
# planner) is the wrapper script read from stdin (it may exec "$REAL/dronegame-ROLE", the real
# one, REAL set for it): the launcher runs from DIR/inst/bin/dronegame. Copies, not links: a
# process finds its children and share/ from /proc/self/exe.
#   wrapped_build "$tmp" "$bin" [ROLE] <<'SCRIPT' ... SCRIPT
wrapped_build() {
  local dir=$1 real role=${3:-planner} b
  real=$(cd "$(dirname "$2")" && pwd)
  mkdir -p "$dir/inst/bin"
  for b in dronegame dronegame-world dronegame-monitor dronegame-planner; do
    [ "$b" = "dronegame-$role" ] || cp "$real/$b" "$dir/inst/bin/"
  done
  ln -s "$real/../share" "$dir/inst/share"
  { echo "#!/bin/bash"; echo "REAL='$real'"; cat; } > "$dir/inst/bin/dronegame-$role"
  chmod +x "$dir/inst/bin/dronegame-$role"
}

# Runs the head-on scenario, 4 drones in 2 planner processes, startup_timeout_s 6, from the build
# wrapped_build made in DIR, into DIR/run (its output in DIR/run.log): a run whose planner
# process 1 the wrapper keeps from joining, so the readiness barrier fails, exit 3 (else FAIL).
#   wrapped_run_fails_readiness "$tmp" "$src"
wrapped_run_fails_readiness() {
  local dir=$1 src=$2 rc=0
  "$dir/inst/bin/dronegame" run "$src/configs/headon.yaml" --out "$dir/run" --set scenario.drones=4 \
    --set swarm.drones_per_process=2 --set swarm.startup_timeout_s=6 > "$dir/run.log" 2>&1 || rc=$?
  [ "$rc" -eq 3 ] || { echo "FAIL: exit $rc, want 3"; cat "$dir/run.log"; exit 1; }
}
