#!/usr/bin/env bash
# How `build` scales: wall time and peak memory against scene vertices (synth large seed 1, one
# camera path, its surfaces sampled at 4 / 2 / 1.15 / 0.8 cm) and against frames (the same
# scene at 2 cm with build strides 20 / 10 / 5 / 2, and a 400-frame ScanNet render of
# scene0000_00 at strides 8 / 4 / 2 / 1). Prints Markdown tables, the exponents of least-squares
# fits of log(time) on log(size), and with gnuplot (Debian gnuplot-nox) draws a log–log PNG.
#
#   bench/scaling_report.sh [--bin BIN] [--work DIR] [--png FILE]
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/test/apps/octree-graph/octree-graph"
work="${TMPDIR:-/tmp}/og-scaling"
png="$root/docs/images/build_scaling.png"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --png) png=$2; shift 2 ;;
    *) echo "usage: $0 [--bin BIN] [--work DIR] [--png FILE]" >&2; exit 2 ;;
  esac
done
data="${OG_DATA_DIR:-$root/../shared/data}"
[[ -x "$bin" ]] || { echo "$0: $bin: not built (ninja -C build/test)" >&2; exit 2; }
mkdir -p "$work"

scan() {  # folder, synth config JSON
  if [[ ! -f "$1/.complete" ]]; then
    echo "$2" > "$work/config.json"
    "$bin" synth --preset large --seed 1 --config "$work/config.json" --out "$1" -q
    touch "$1/.complete"
  fi
}
# One build: prints "vertices frames seconds peak_MB lift_merge_s".
measure() {  # folder, extra build options…
  local folder=$1
  shift
  rm -rf "$work/out"
  "$bin" build "$folder" "$@" --out "$work/out" -q
  python3 - "$work/out/report.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
m = r["mapping"]
stages = {s["stage"]: s["seconds"] for s in r["stages"]}
print(m["vertices"], m["frames"]["total"], f"{r['seconds_total']:.3f}",
      f"{r['peak_rss_bytes'] / 2**20:.0f}", f"{stages['lift_merge']:.3f}")
EOF
}

: > "$work/vertices.dat"
for spacing in 0.04 0.02 0.0115 0.008; do
  scan "$work/large_$spacing" "{\"cloud_spacing\": $spacing}"
  measure "$work/large_$spacing" >> "$work/vertices.dat"
done
: > "$work/frames.dat"
for stride in 20 10 5 2; do
  measure "$work/large_0.02" --stride "$stride" >> "$work/frames.dat"
done
render="$work/scene0000_00"
if [[ ! -f "$render/.complete" ]]; then
  echo '{"trajectory":{"frame_stride":3}}' > "$work/trajectory.json"
  "$bin" render-cloud "$data/scannet-scene0000/scene0000_00_vert_all.npy" --out "$render" \
    --frames 400 --config "$work/trajectory.json" -q
  touch "$render/.complete"
fi
: > "$work/scannet.dat"
for stride in 8 4 2 1; do
  measure "$render" --stride "$stride" >> "$work/scannet.dat"
done

python3 - "$work" <<'EOF'
import math, sys
work = sys.argv[1]
def rows(name):
    return [list(map(float, l.split())) for l in open(f"{work}/{name}.dat") if l.strip()]
def slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)
for name, title, col in (("vertices", "synth large seed 1, surface sampling 4 / 2 / 1.15 / 0.8 cm", 0),
                         ("frames", "synth large seed 1 at 2 cm, stride 20 / 10 / 5 / 2", 1),
                         ("scannet", "scene0000_00 render (400 frames), stride 8 / 4 / 2 / 1", 1)):
    r = rows(name)
    print(f"\n{title}\n")
    print("| vertices | frames | build | lift + merge | peak RSS |")
    print("|---|---|---|---|---|")
    for v, f, s, mb, lm in r:
        print(f"| {int(v):,} | {int(f)} | {s:.2f} s | {lm:.2f} s | {int(mb)} MB |")
    xs = [x[col] for x in r]
    print(f"\nexponent of build time in {'vertices' if col == 0 else 'frames'}: "
          f"{slope(xs, [x[2] for x in r]):.2f}; of peak memory: {slope(xs, [x[3] for x in r]):.2f}")
EOF

if command -v gnuplot > /dev/null; then
  mkdir -p "$(dirname "$png")"
  gnuplot <<EOF
set terminal pngcairo size 900,420 font "DejaVu Sans,10" noenhanced
set output "$png"
set multiplot layout 1,2
set logscale xy
set grid
set key top left
set ylabel "build wall time (s)"
set title "build time against scene vertices (116 frames)"
set xlabel "vertices"
plot "$work/vertices.dat" using 1:3 with linespoints pt 7 title "synth large seed 1", \
     x/1e6*3 dashtype 2 lc rgb "gray" title "linear (slope 1)"
set title "build time against frames"
set xlabel "frames used"
plot "$work/frames.dat" using 2:3 with linespoints pt 7 title "synth large, 0.9 M vertices", \
     "$work/scannet.dat" using 2:3 with linespoints pt 5 title "ScanNet render, 41 k vertices", \
     x/100.0 dashtype 2 lc rgb "gray" title "linear (slope 1)"
unset multiplot
EOF
  echo "plot: $png"
fi
