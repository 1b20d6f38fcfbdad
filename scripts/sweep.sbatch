#!/usr/bin/env bash
# A monoslam sweep as a Slurm array job: array task I runs shard I/N of the experiment's runs
# into OUT/shard-I; a job that waits for the array merges the N shards into OUT/all (summary.csv
# as the unsharded sweep writes it but for time_ms, and the plots):
#
#   jobid=$(sbatch --parsable --array=0-7 scripts/sweep.sbatch EXPERIMENT.json OUT)
#   sbatch --dependency=afterok:"$jobid" --wrap "monoslam sweep merge OUT/shard-* --out OUT/all"
#
# Task ids are the 0-based shard indices: --array=0-(N-1), N = the array's task count unless
# given as a third argument, which a task run again needs (after a failure, task 3 of 8:
# `sbatch --array=3 scripts/sweep.sbatch EXPERIMENT.json OUT 8` resumes shard 3/8).
# MONOSLAM names the binary (default: monoslam on the PATH); each task runs --cpus-per-task threads.
#SBATCH --job-name=monoslam-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=monoslam-sweep-%A_%a.out
set -euo pipefail

usage="usage: sbatch --array=0-N-1 scripts/sweep.sbatch EXPERIMENT.json OUT [N]"
experiment=${1:?$usage}
out=${2:?$usage}
task=${SLURM_ARRAY_TASK_ID:?not a Slurm array task; $usage}
if [ $# -ge 3 ]; then
    shards=$3
else
    shards=${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task; $usage}
    if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_STEP:-1}" != 1 ]; then
        echo "sweep.sbatch: the array must be --array=0-$((shards - 1)) (task ids are the shards, from 0)," \
            "or give N as the third argument" >&2
        exit 2
    fi
fi
mkdir -p "$out"
exec "${MONOSLAM:-monoslam}" sweep "$experiment" --out "$out/shard-$task" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$task/$shards"
