#!/usr/bin/env bash
# A sweep spread over a cluster with no new service: a Slurm array job, one shard per task,
# then one merge. Every task runs `dronegame sweep --shard K/N` into a directory of its own on
# the shared file system; the run numbers are the unsharded sweep's, so the merged table.csv is
# the one a single machine would write (docs/config.md, "Sweeps over many machines").
#   sbatch --array=1-20 scripts/slurm_sweep.sh configs/sweeps/table1.yaml runs/table1
#   # when every task is done:
#   build/bin/dronegame merge runs/table1/shard_* --out runs/table1/merged
#   # tasks that hit their time limit (Slurm does not run them again by itself): the same
#   # array submitted again with RESUME=1 continues each shard, its completed runs kept
#   sbatch --array=1-20 --export=ALL,RESUME=1 scripts/slurm_sweep.sh configs/sweeps/table1.yaml runs/table1
# Environment: DRONEGAME, the dronegame binary (default build/bin/dronegame under the directory
# the job was submitted from, else `dronegame` on PATH, an installed tree); RESUME=1, above.
#SBATCH --job-name=dronegame-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
# (out: a directory of its own for each array; shard_* of an earlier array of another size in it
# would make the merge refuse the mix)
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: sbatch --array=1-N scripts/slurm_sweep.sh SWEEP.yaml OUT_DIR" >&2; exit 2; }
sweep=$1; out=$2
# Shard K of N from the task's place in the array (any first id; a step other than 1 is refused).
for v in SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_MIN SLURM_ARRAY_TASK_MAX SLURM_ARRAY_TASK_COUNT; do
  [ -n "${!v:-}" ] || { echo "slurm_sweep.sh: $v is not set: run as an array job (sbatch --array=1-N)" >&2; exit 2; }
done
id=$SLURM_ARRAY_TASK_ID; min=$SLURM_ARRAY_TASK_MIN; n=$SLURM_ARRAY_TASK_COUNT
[ "$((SLURM_ARRAY_TASK_MAX - min + 1))" -eq "$n" ] ||
  { echo "slurm_sweep.sh: array ids must be contiguous (--array=A-B), not $min-$SLURM_ARRAY_TASK_MAX in $n tasks" >&2; exit 2; }
k=$((id - min + 1))
[ "$k" -ge 1 ] && [ "$k" -le "$n" ] ||
  { echo "slurm_sweep.sh: task id $id is outside the array $min-$SLURM_ARRAY_TASK_MAX" >&2; exit 2; }
bin=${DRONEGAME:-}
if [ -z "$bin" ]; then
  if [ -x build/bin/dronegame ]; then bin=build/bin/dronegame
  elif command -v dronegame > /dev/null; then bin=dronegame
  else
    echo "slurm_sweep.sh: no build/bin/dronegame under $(pwd) and no dronegame on PATH: submit from the repository or set DRONEGAME" >&2
    exit 2
  fi
fi
# The shard is started anew (--replace), unless the task continues one: Slurm ran it again
# (requeued after a node failure or a preemption, SLURM_RESTART_COUNT > 0; a task that hit its
# time limit is not requeued) or the array was submitted again with RESUME=1. Continuing keeps
# the runs the shard completed (sweep --resume; a shard directory of another sweep is refused,
# exit 2); a shard that never began (no shard.json) starts anew either way.
mode=--replace
case ${RESUME:-0} in
  0) ;;
  1) [ -f "$out/shard_$k/shard.json" ] && mode=--resume ;;
  *) echo "slurm_sweep.sh: RESUME must be 0 or 1, not '$RESUME'" >&2; exit 2 ;;
esac
restarts=${SLURM_RESTART_COUNT:-0}
case $restarts in
  '' | *[!0-9]*) echo "slurm_sweep.sh: SLURM_RESTART_COUNT must be a whole number, not '$restarts'" >&2; exit 2 ;;
esac
[ "$restarts" -gt 0 ] && [ -f "$out/shard_$k/shard.json" ] && mode=--resume
# (exec: a signal to the task's shell reaches the sweep, which marks what it had not finished)
exec "$bin" sweep "$sweep" --out "$out/shard_$k" "$mode" --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$k/$n"
