#!/usr/bin/env bash
# End-to-end `build` report on a 400-frame render of ScanNet scene0000_00 (../shared/data), with
# perception in the NumPy np.savez_compressed layout (bool masks (M, 480, 640), float32) and in
# the project's own layout (packed bits, float16): wall time, per-stage seconds, peak memory,
# frames/s, and the time to read every perception file. Each binary runs side by side on the
# same files, so ratios hold on a noisy machine.
#
#   bench/build_report.sh [--bin BIN] [--baseline BIN] [--work DIR] [--runs N]
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/test/apps/octree-graph/octree-graph"
baseline=""
work="${TMPDIR:-/tmp}/og-build-report"
runs=3
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --baseline) baseline=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    *) echo "usage: $0 [--bin BIN] [--baseline BIN] [--work DIR] [--runs N]" >&2; exit 2 ;;
  esac
done
data="${OG_DATA_DIR:-$root/../shared/data}"
cloud="$data/scannet-scene0000/scene0000_00_vert_all.npy"
[[ -x "$bin" ]] || { echo "$0: $bin: not built (ninja -C build/test)" >&2; exit 2; }
[[ -f "$cloud" ]] || { echo "$0: $cloud: shared data not found" >&2; exit 2; }
mkdir -p "$work"

# The scans, made once: own layout from render-cloud, NumPy layout by the oracle beside it.
own="$work/scene0000_00"
numpy="$work/numpy/scene0000_00"
if [[ ! -f "$own/.complete" ]]; then
  echo '{"trajectory":{"frame_stride":3}}' > "$work/trajectory.json"
  "$bin" render-cloud "$cloud" --out "$own" --frames 400 --config "$work/trajectory.json" -q
  touch "$own/.complete"
fi
if [[ ! -f "$numpy/.complete" ]]; then
  rm -rf "$numpy"
  mkdir -p "$(dirname "$numpy")"
  cp -al "$own" "$numpy"
  rm -rf "$numpy/perception"
  "$bin" oracle "$numpy" --unpacked --float32 -q
  touch "$numpy/.complete"
fi

now() { echo "$EPOCHREALTIME"; }
sub() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a - b }'; }
less() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }
report() {  # binary scan label
  local b=$1 scan=$2 label=$3 out="$work/out"
  local best=""
  for ((r = 0; r < runs; ++r)); do
    rm -rf "$out"
    local t0 t1
    t0=$(now)
    "$b" build "$scan" --stride 1 --out "$out" -q
    t1=$(now)
    local wall
    wall=$(sub "$t1" "$t0")
    if [[ -z "$best" ]] || less "$wall" "$best"; then
      best=$wall
      cp "$out/report.json" "$work/best.json"
    fi
  done
  local t0 t1
  t0=$(now)
  "$b" perception-info "$scan/perception" > /dev/null
  t1=$(now)
  python3 - "$work/best.json" "$label" "$best" "$(sub "$t1" "$t0")" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
label, wall, read = sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
stages = {s["stage"]: s["seconds"] for s in r["stages"]}
m = r["mapping"]["seconds"]
frames = r["mapping"]["frames"]["total"]
print(f"| {label} | {wall:.2f} s | {frames / wall:.0f} | {r['peak_rss_bytes'] / 2**20:.0f} MB "
      f"| {read:.2f} s | {stages.get('lift_merge', 0):.2f} / {stages.get('ifa', 0):.2f} s "
      f"| {m['load']:.2f} / {m['lift']:.2f} / {m['merge']:.2f} s |")
EOF
}

echo "| binary, perception layout | build --stride 1 (best of $runs) | frames/s | peak RSS | read all perception | lift_merge / ifa stages | load / lift (thread-summed) / merge |"
echo "|---|---|---|---|---|---|---|"
for b in $baseline "$bin"; do
  name=$(basename "$(dirname "$b")")/$(basename "$b")
  [[ "$b" == "$baseline" ]] && name="baseline"
  [[ "$b" == "$bin" ]] && name="this build"
  report "$b" "$numpy" "$name, NumPy savez_compressed"
  report "$b" "$own" "$name, own (packed, float16)"
done
