#!/usr/bin/env bash
# The job after an `octree-graph batch` array (afterany): collects every scan's record into
# OUT/summary.json / .csv and scores the dataset (OUT/dataset/<kind>.json and .csv). Exit 0 when
# every scan succeeded. Submitted by scripts/slurm/submit.
#SBATCH --job-name=og-batch-eval
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
set -euo pipefail
: "${OG_PROGRAM:?set by scripts/slurm/submit}" "${OG_BATCH_DIR:?set by scripts/slurm/submit}"
mapfile -t args < "$OG_BATCH_DIR/slurm/batch.args"
status=0
"$OG_PROGRAM" batch "${args[@]}" --report-only || status=$?
mapfile -t kinds < "$OG_BATCH_DIR/slurm/eval.kinds"
mkdir -p "$OG_BATCH_DIR/dataset"
for kind in "${kinds[@]}"; do
  [[ -n $kind ]] || continue
  out=(--json "$OG_BATCH_DIR/dataset/$kind.json" --csv "$OG_BATCH_DIR/dataset/$kind.csv")
  case $kind in
    instance) "$OG_PROGRAM" eval instance --pred "$OG_BATCH_DIR" "${out[@]}" ;;
    agnostic) "$OG_PROGRAM" eval instance --class-agnostic --pred "$OG_BATCH_DIR" "${out[@]}" ;;
    semantic) "$OG_PROGRAM" eval semantic --pred "$OG_BATCH_DIR" "${out[@]}" ;;
    retrieval|planning) "$OG_PROGRAM" eval "$kind" "$OG_BATCH_DIR" "${out[@]}" ;;
    *) echo "evaluate.sbatch: unknown evaluation $kind" >&2; status=2 ;;
  esac || status=$?
done
exit $status
