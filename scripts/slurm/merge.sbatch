#!/usr/bin/env bash
# The merge step of a sharded `mom generate`: a job that depends on the array of
# scripts/slurm/generate.sbatch (sbatch --dependency=afterok:ARRAY_JOB_ID) and writes the dataset that a
# single `mom generate` with the same settings writes, byte for byte. See docs/scaling.md.
#
# Settings (environment variables): SHARDS, OUTDIR (required), MOM (default: mom on PATH), DATASET (the
# output, default OUTDIR/dataset.momd), MERGE_ARGS (more `mom merge` options, e.g. --npy OUTDIR/npy).
#
# It merges every OUTDIR/shards/shard-*-of-SHARDS.momshard; `mom merge` refuses, naming the shards, when
# some are missing (rerun those tasks, then this job), and names the file when one is corrupt or belongs
# to another run.
#
#SBATCH --job-name=mom-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=mom-merge-%j.out
set -euo pipefail

: "${SHARDS:?set SHARDS (the run shard count)}"
: "${OUTDIR:?set OUTDIR (the run folder)}"
MOM=${MOM:-mom}
DATASET=${DATASET:-$OUTDIR/dataset.momd}

shopt -s nullglob
shards=("$OUTDIR"/shards/shard-*-of-"$SHARDS".momshard)
if [ ${#shards[@]} -eq 0 ]; then
    echo "no shard files OUTDIR/shards/shard-*-of-$SHARDS.momshard in $OUTDIR" >&2
    exit 2
fi
echo "merging ${#shards[@]} of $SHARDS shards into $DATASET"
# shellcheck disable=SC2086 # MERGE_ARGS is a list of options.
exec "$MOM" merge "${shards[@]}" ${MERGE_ARGS:-} --out "$DATASET"
