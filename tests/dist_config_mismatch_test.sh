#!/usr/bin/env bash
# A member started from another config is refused by name, never mixed in: planner process 1
# runs a copy of the run's config.yaml with another game.beta0 (as a host started by hand from
# an edited file would; a probe ran such a run to "complete" with other trajectories). The world
# refuses its Status (members.h: the resolved configs' hashes differ), the readiness barrier
# fails with exit 3 and says why, and the launcher and the summary name it. The launcher runs
# from a copy of the build whose dronegame-planner edits the config for process 1 only.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
wrapped_build "$tmp" "$bin" <<SCRIPT
args=("\$@")
case "\$*" in
  *"--process 1")
    for i in "\${!args[@]}"; do
      if [ "\${args[\$i]}" = --config ]; then
        sed 's/^  beta0: .*/  beta0: 20/' "\${args[\$((i + 1))]}" > "$tmp/other.yaml"
        args[\$((i + 1))]="$tmp/other.yaml"
      fi
    done ;;
esac
exec "\$REAL/dronegame-planner" "\${args[@]}"
SCRIPT
wrapped_run_fails_readiness "$tmp" "$src"
grep -q "beta0: 20" "$tmp/other.yaml" || { echo "FAIL: the other config was not made"; exit 1; }
grep -q "refused: 'planner-1' runs another config (its resolved config's hash [0-9a-f]*, this process's [0-9a-f]*)" \
  "$tmp/run/logs/world.log" ||
  { echo "FAIL: the world does not say that planner-1 runs another config"; cat "$tmp/run/logs/world.log"; exit 1; }
grep -q "runs another config" "$tmp/run.log" ||
  { echo "FAIL: the user is not told"; cat "$tmp/run.log"; exit 1; }
# (planner 1 and the world time out about together: either may be the first the launcher names)
grep -q '"stop_reason": "the \(world\|planner-1\) process failed (exit code 3)' "$tmp/run/summary.json" ||
  { echo "FAIL: the summary does not say why the run stopped"; grep stop_reason "$tmp/run/summary.json"; exit 1; }
# (its drop of the world's Status, logged as it came: the launcher may stop it before its own
# timeout says so again)
grep -q "dronegame/status from [0-9a-f]*: 'world' runs another config" "$tmp/run/logs/planner-1.log" ||
  { echo "FAIL: planner 1 does not say why it matched nothing"; cat "$tmp/run/logs/planner-1.log"; exit 1; }
grep -q '"complete": false' "$tmp/run/summary.json" || { echo "FAIL: the summary is not marked incomplete"; exit 1; }
echo "ok: a planner process with another config is refused by name ($(grep -o "refused: [^(]*" "$tmp/run/logs/world.log" | head -1))"
# A member refused for another config: the barrier gives up 5 s later, not at startup_timeout_s
# (it waited all of it, 120 s by default, though the member was refused by name within 0.2 s).
rc=0
start=$SECONDS
"$tmp/inst/bin/dronegame" run "$src/configs/headon.yaml" --out "$tmp/long" --set scenario.drones=4 \
  --set swarm.drones_per_process=2 --set swarm.startup_timeout_s=60 > "$tmp/long.log" 2>&1 || rc=$?
[ "$rc" -eq 3 ] && [ $((SECONDS - start)) -lt 25 ] &&
  grep -q "readiness barrier given up (a member refused for another config for 5 s)" "$tmp/long/logs/world.log" ||
  { echo "FAIL: a refused member: exit $rc after $((SECONDS - start)) s, want 3 well before the 60 s timeout"; cat "$tmp/long/logs/world.log"; exit 1; }
echo "ok: the barrier gives up $((SECONDS - start)) s after the start when a member runs another config"
assert_clean "$tmp" "$tmp/shm.before"
