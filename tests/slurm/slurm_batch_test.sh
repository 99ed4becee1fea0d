#!/usr/bin/env bash
# `octree-graph batch` on a real Slurm: a private one-node cluster on this machine
# (local_cluster.sh), scripts/slurm/submit over three synthetic scans (an array of 3 shard
# tasks + the dependent evaluation job), outputs compared byte by byte with a local `batch`.
#   slurm_batch_test.sh OCTREE_GRAPH DATA_DIR
# Fails with the reason when the daemons cannot start; stops the daemons it started.
set -euo pipefail
program=$(realpath "$1")
data=$2
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/og-slurm-test.XXXXXX")
cluster="$work/cluster"
cleanup() {
  "$here/local_cluster.sh" stop "$cluster" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "slurm_batch_test: FAIL: $*" >&2; exit 1; }

command -v slurmctld >/dev/null || fail "Slurm is not installed (scripts/install-deps installs slurm-wlm and munge)"
t0=$(date +%s.%N)
"$here/local_cluster.sh" start "$cluster" || fail "the one-node Slurm cluster did not start (reason above)"
t1=$(date +%s.%N)
eval "$("$here/local_cluster.sh" env "$cluster")"

echo '{"cloud_spacing": 0.05, "write_mesh": false, "max_frames": 24}' > "$work/synth.json"
for seed in 1 2 3; do
  "$program" synth --preset small --seed "$seed" --config "$work/synth.json" --data "$data" \
    --out "$work/scans/seed$seed" -q
done
options=(--data "$data" --stride 2)

t2=$(date +%s.%N)
"$program" batch "$work/scans" --out "$work/local" --eval agnostic "${options[@]}" -q
t3=$(date +%s.%N)

ids=$("$root/scripts/slurm/submit" "$work/scans" --out "$work/slurm" --shards 3 --cpus 1 --mem 1G \
  --time 00:10:00 --eval agnostic --program "$program" -- "${options[@]}")
array=$(awk '/^array/ {print $2}' <<< "$ids")
evaluate=$(awk '/^evaluate/ {print $2}' <<< "$ids")
[[ -n $array && -n $evaluate ]] || fail "submit printed no job ids: $ids"
"$here/local_cluster.sh" wait "$cluster" "$array" 300 || fail "array job $array did not finish in 300 s"
"$here/local_cluster.sh" wait "$cluster" "$evaluate" 300 || fail "evaluate job $evaluate did not finish in 300 s"
t4=$(date +%s.%N)

for task in 0 1 2; do
  [[ -f $work/slurm/slurm/task-$task.out ]] || fail "task $task left no output"
  grep -q "shard $task/3 (1 scans)" "$work/slurm/slurm/task-$task.out" ||
    fail "task $task did not take shard $task/3: $(cat "$work/slurm/slurm/task-$task.out")"
done
grep -q "3 ok, 0 failed, 0 pending of 3 scans" "$work/slurm/slurm/evaluate.out" ||
  fail "the evaluation job did not see 3 complete scans: $(cat "$work/slurm/slurm/evaluate.out")"
for seed in 1 2 3; do
  for f in scene.ogx vertex_labels.npy vertex_instances.npy "pred/seed$seed.txt" "pred_agnostic/seed$seed.txt" \
    eval/agnostic.json; do
    cmp -s "$work/local/seed$seed/$f" "$work/slurm/seed$seed/$f" || fail "seed$seed/$f differs from the local batch"
  done
done
[[ -s $work/slurm/dataset/agnostic.csv ]] || fail "no dataset-level score (dataset/agnostic.csv)"
"$program" eval instance --class-agnostic --pred "$work/local" --csv "$work/local.csv" >/dev/null
cmp -s "$work/local.csv" "$work/slurm/dataset/agnostic.csv" || fail "the dataset scores differ from the local ones"

python3 - "$t0" "$t1" "$t2" "$t3" "$t4" "$work/slurm/summary.json" <<'PY'
import json, sys
t0, t1, t2, t3, t4 = map(float, sys.argv[1:6])
s = json.load(open(sys.argv[6]))
build = sum(x["build_seconds"] + x["eval_seconds"] for x in s["scans"])
print(f"slurm_batch_test: cluster start {t1 - t0:.1f} s; local batch {t3 - t2:.2f} s; "
      f"Slurm submit to evaluated {t4 - t3:.1f} s for 3 tasks + 1 job "
      f"(scan work {build:.2f} s, overhead {(t4 - t3 - build) / 4:.1f} s per job)")
PY
echo "slurm_batch_test: PASS"
