#!/usr/bin/env bash
# One shard of a sharded `mom generate` per task of a SLURM job array: task I of an array 0-(N-1) writes
# shard I of N. See docs/scaling.md; scripts/slurm/submit.sh submits this array and the dependent merge.
#
# Settings (environment variables, exported to the job by sbatch):
#   FAMILY    the problem family (paper-cartpole, quadrotor-maze, ...)               required
#   STARTS    start states of the whole run (all shards together)                     required
#   SHARDS    the run's shard count N (the array is 0-(N-1), or some of those tasks)  required
#   OUTDIR    the run's folder on a file system all nodes share                       required
#   SEED      the dataset seed                                                        default 0
#   MOM       the mom binary                                                          default: mom on PATH
#   THREADS   worker threads                                           default: SLURM_CPUS_PER_TASK or 1
#   CHECKPOINT_EVERY  seconds between checkpoints                                     default 30
#   GENERATE_ARGS     more `mom generate` options, split on spaces (--max-iter 500 --per-start 10 ...)
#
# Task I writes OUTDIR/shards/shard-I-of-N.momshard (atomically: a temporary file renamed into place) and,
# while it runs, checkpoints its finished starts to that path + `.checkpoint`. A task that is requeued,
# preempted, timed out or killed and run again continues from the checkpoint; a task whose shard file
# already exists has nothing to do and exits at once, so resubmitting the whole array reruns only the
# tasks that did not finish. The shard is always given explicitly (--shard I/N): a resubmission of some
# tasks only (sbatch --array=3,17) has its own SLURM_ARRAY_TASK_COUNT, not the run's shard count.
#
#SBATCH --job-name=mom-generate
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=mom-generate-%A_%a.out
set -euo pipefail

: "${FAMILY:?set FAMILY (the problem family)}"
: "${STARTS:?set STARTS (start states of the whole run)}"
: "${SHARDS:?set SHARDS (the run shard count)}"
: "${OUTDIR:?set OUTDIR (the run folder, on a shared file system)}"
: "${SLURM_ARRAY_TASK_ID:?not a task of a job array (submit with sbatch --array=0-$((SHARDS - 1)))}"
MOM=${MOM:-mom}
SEED=${SEED:-0}
THREADS=${THREADS:-${SLURM_CPUS_PER_TASK:-1}}
CHECKPOINT_EVERY=${CHECKPOINT_EVERY:-30}

shard=$SLURM_ARRAY_TASK_ID
if [ "$shard" -ge "$SHARDS" ]; then
    echo "task $shard: the run has $SHARDS shards (0 to $((SHARDS - 1)))" >&2
    exit 2
fi
out=$OUTDIR/shards/shard-$shard-of-$SHARDS.momshard
mkdir -p "$OUTDIR/shards"
if [ -e "$out" ]; then
    echo "shard $shard/$SHARDS: $out exists (written atomically, so complete); nothing to do"
    exit 0
fi
echo "shard $shard/$SHARDS of $FAMILY ($STARTS starts, seed $SEED) on $(hostname) with $THREADS threads," \
    "job ${SLURM_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}"
# shellcheck disable=SC2086 # GENERATE_ARGS is a list of options.
exec "$MOM" generate "$FAMILY" --starts "$STARTS" --seed "$SEED" --shard "$shard/$SHARDS" \
    --threads "$THREADS" --checkpoint-every "$CHECKPOINT_EVERY" ${GENERATE_ARGS:-} --out "$out"
