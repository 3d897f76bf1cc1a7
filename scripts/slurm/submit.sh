#!/usr/bin/env bash
# Submits a sharded `mom generate` to SLURM: the job array of scripts/slurm/generate.sbatch (one shard per
# task) and the merge job (scripts/slurm/merge.sbatch) that runs once every task has succeeded. Prints
# the two job ids ("ARRAY_JOB MERGE_JOB"). See docs/scaling.md.
#
# Settings: the environment variables of generate.sbatch and merge.sbatch (FAMILY, STARTS, SHARDS,
# OUTDIR, SEED, MOM, THREADS, CHECKPOINT_EVERY, GENERATE_ARGS, DATASET, MERGE_ARGS) and
#   TASKS        which tasks to submit (sbatch --array syntax)   default 0-(SHARDS-1); e.g. 3,17 to rerun two
#   MAX_RUNNING  at most this many tasks at once (the array's %) default: no limit
#   SBATCH_ARGS  more sbatch options for both jobs (--partition=..., --account=...), split on spaces
#   GENERATE_SBATCH_ARGS, MERGE_SBATCH_ARGS  more sbatch options for the array or the merge only
#                (--time=..., --mem=...)
# The array's tasks get --cpus-per-task=THREADS (default 1). Logs go to OUTDIR/logs/.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
: "${FAMILY:?set FAMILY}" "${STARTS:?set STARTS}" "${SHARDS:?set SHARDS}" "${OUTDIR:?set OUTDIR}"
export FAMILY STARTS SHARDS OUTDIR
TASKS=${TASKS:-0-$((SHARDS - 1))}
THREADS=${THREADS:-1}
export THREADS
mkdir -p "$OUTDIR/logs" "$OUTDIR/shards"
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options.
array=$(sbatch --parsable ${SBATCH_ARGS:-} ${GENERATE_SBATCH_ARGS:-} \
    --array="$TASKS${MAX_RUNNING:+%$MAX_RUNNING}" --cpus-per-task="$THREADS" --job-name="mom-generate-$FAMILY" \
    --output="$OUTDIR/logs/generate-%A_%a.out" "$here/generate.sbatch")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} ${MERGE_SBATCH_ARGS:-} \
    --dependency="afterok:$array" --kill-on-invalid-dep=yes --job-name="mom-merge-$FAMILY" --output="$OUTDIR/logs/merge-%j.out" "$here/merge.sbatch")
merge=${merge%%;*}
echo "$array $merge"
