#!/usr/bin/env bash
# A sweep spread over a cluster with no new service: a Slurm array job, one shard per task,
# then one merge. Every task runs `dronegame sweep --shard K/N` into a directory of its own on
# the shared file system; the run numbers are the unsharded sweep's, so the merged table.csv is
# the one a single machine would write (docs/config.md, "Sweeps over many machines").
#   sbatch --array=1-20 scripts/slurm_sweep.sh configs/sweeps/table1.yaml runs/table1
#   # when every task is done:
#   build/bin/dronegame merge runs/table1/shard_* --out runs/table1/merged
#SBATCH --job-name=dronegame-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
set -euo pipefail
sweep=$1; out=$2
# Shard K of N from the task's place in the array (any first id; a step other than 1 is refused).
id=${SLURM_ARRAY_TASK_ID:?run as an array job (sbatch --array=1-N)}
min=${SLURM_ARRAY_TASK_MIN:?run as an array job}
n=${SLURM_ARRAY_TASK_COUNT:?run as an array job}
[ "$((SLURM_ARRAY_TASK_MAX - min + 1))" -eq "$n" ] || { echo "array ids must be contiguous (--array=A-B)"; exit 2; }
k=$((id - min + 1))
bin=${DRONEGAME:-build/bin/dronegame}
"$bin" sweep "$sweep" --out "$out/shard_$k" --replace --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$k/$n"
