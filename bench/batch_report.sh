#!/usr/bin/env bash
# Throughput of `octree-graph batch` on this machine: scans per hour and memory per job for
# synth small scans (seeds 1-4, all frames) and 400-frame ScanNet renders (scene0000_00/01),
# with --jobs 1 and --jobs 2 side by side (docs/batch.md).
#   bench/batch_report.sh [--bin BIN] [--work DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/test/apps/octree-graph/octree-graph"
work="${TMPDIR:-/tmp}/og-batch-report"
while [[ $# -gt 0 ]]; do
  case $1 in
    --bin) bin=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    *) echo "usage: $0 [--bin BIN] [--work DIR]" >&2; exit 2 ;;
  esac
done
data="${OG_DATA_DIR:-$root/../shared/data}"
[[ -x "$bin" ]] || { echo "$0: $bin: not built (ninja -C build/test)" >&2; exit 2; }
mkdir -p "$work/synth" "$work/renders"

for seed in 1 2 3 4; do
  [[ -f $work/synth/small$seed/.complete ]] && continue
  "$bin" synth --preset small --seed "$seed" --data "$data" --out "$work/synth/small$seed" -q
  touch "$work/synth/small$seed/.complete"
done
echo '{"trajectory":{"frame_stride":3}}' > "$work/trajectory.json"
for scene in scene0000_00 scene0000_01; do
  [[ -f $work/renders/$scene/.complete ]] && continue
  "$bin" render-cloud "$data/scannet-scene0000/${scene}_vert_all.npy" --out "$work/renders/$scene" \
    --frames 400 --config "$work/trajectory.json" -q
  touch "$work/renders/$scene/.complete"
done

report() {  # label, summary.json
  python3 - "$1" "$2" <<'PY'
import json, sys
s = json.load(open(sys.argv[2]))
run, scans = s["run"], s["scans"]
peak = max(x["peak_rss_bytes"] for x in scans) / 2**20
mean = sum(x["build_seconds"] for x in scans) / len(scans)
print(f"{sys.argv[1]:<28} {len(scans)} scans  wall {run['wall_seconds']:7.2f} s  "
      f"{run['scans_per_hour']:8.0f} scans/h  mean build {mean:6.2f} s  peak/job {peak:5.0f} MB")
PY
}
for jobs in 1 2; do
  rm -rf "$work/out-synth-$jobs" "$work/out-renders-$jobs"
  "$bin" batch "$work/synth" --out "$work/out-synth-$jobs" --data "$data" --jobs "$jobs" -q
  report "synth small, --jobs $jobs" "$work/out-synth-$jobs/summary.json"
  "$bin" batch "$work/renders" --out "$work/out-renders-$jobs" --data "$data" --stride 1 --jobs "$jobs" -q
  report "ScanNet 400 frames, --jobs $jobs" "$work/out-renders-$jobs/summary.json"
done
