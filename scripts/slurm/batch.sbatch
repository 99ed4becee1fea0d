#!/usr/bin/env bash
# One task of an `octree-graph batch` Slurm array: the shard is the array task's
# (SLURM_ARRAY_TASK_ID / _COUNT), each scan built with the task's CPUs. Submitted by
# scripts/slurm/submit, which writes OUT/slurm/batch.args (one argument per line).
#SBATCH --job-name=og-batch
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=02:00:00
set -euo pipefail
: "${OG_PROGRAM:?set by scripts/slurm/submit}" "${OG_BATCH_DIR:?set by scripts/slurm/submit}"
mapfile -t args < "$OG_BATCH_DIR/slurm/batch.args"
exec "$OG_PROGRAM" batch "${args[@]}" --jobs 1 --threads "${SLURM_CPUS_PER_TASK:-0}"
