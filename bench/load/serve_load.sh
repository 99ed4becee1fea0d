#!/usr/bin/env bash
# Load test of `octree-graph serve` on loopback (docs/reliability.md): wrk with C connections
# for S seconds against a mix of GET /api/graph, POST /api/query, POST /api/plan (and 1 in 11
# malformed queries, which must get 400), while 50 slow clients trickle headers byte by byte
# and 20 send bodies that never finish. Fails on any connect/read/write error or timeout, any
# 5xx or unexpected status, a slow client that is not cut off, or RSS growth over 50 MB during
# the run (measured after a warm-up run that touches every worker).
#   bench/load/serve_load.sh [--bin BIN] [--connections C] [--seconds S] [--data DIR] [--work DIR]
#                            [--frames N]
# The scene (synth small seed 1, N frames of its path, default all; then build) is made in
# DIR/built unless it is there already.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin="$root/build/test/apps/octree-graph/octree-graph"
connections=1000 seconds=30 data="${OG_DATA_DIR:-$root/../shared/data}" work="" frames=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --bin) bin=$2; shift 2 ;;
    --connections) connections=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --data) data=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    *) echo "usage: $0 [--bin BIN] [--connections C] [--seconds S] [--data DIR] [--work DIR] [--frames N]" >&2; exit 2 ;;
  esac
done
command -v wrk >/dev/null || { echo "serve_load: wrk is not installed (scripts/install-deps)" >&2; exit 1; }
own_work=0
if [[ -z $work ]]; then work=$(mktemp -d "${TMPDIR:-/tmp}/og-load.XXXXXX"); own_work=1; fi
pid=""
cleanup() {
  [[ -n $pid ]] && kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null || true
  if [[ $own_work == 1 ]]; then rm -rf "$work"; fi  # a false test here would be the exit status
}
trap cleanup EXIT

if [[ ! -f $work/built/scene.ogx ]]; then
  "$bin" synth --preset small --seed 1 --frames "$frames" --data "$data" --out "$work/scan" -q
  "$bin" build "$work/scan" --data "$data" --out "$work/built" -q
fi
ulimit -n 65536 2>/dev/null || ulimit -n 4096 2>/dev/null || true
# Under AddressSanitizer (the sanitized CTest run) freed memory waits in a 256 MB quarantine,
# which would read as growth: keep it small, so that RSS still shows what the server holds.
if [[ ${OG_SANITIZED:-0} == 1 ]]; then
  export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}quarantine_size_mb=8:thread_local_quarantine_size_kb=64"
fi
"$bin" serve "$work/built/scene.ogx" --port 0 --data "$data" > "$work/serve.log" 2>&1 &
pid=$!
for _ in $(seq 1 200); do grep -q "serving http" "$work/serve.log" && break; sleep 0.05; done
url=$(grep -o "http://[0-9.:]*" "$work/serve.log" | head -1)
[[ -n $url ]] || { echo "serve_load: serve did not start: $(cat "$work/serve.log")" >&2; exit 1; }
port=${url##*:}
rss() { awk '/VmRSS/ {print $2}' "/proc/$pid/status"; }
rss_before=$(rss)
# A warm-up run first: every worker thread and cache is touched, so that the growth measured
# over the main run is what requests leave behind.
wrk -t2 -c"$connections" -d"$(( seconds < 5 ? seconds : 5 ))s" --timeout 10s -s "$here/mix.lua" "$url" \
  > "$work/warmup.txt" 2>&1
rss_warm=$(rss)

python3 "$here/slow_clients.py" "$port" --trickle 50 --unfinished 20 --limit 5 --seconds "$seconds" \
  > "$work/slow.json" &
slow=$!
wrk -t2 -c"$connections" -d"${seconds}s" --timeout 10s -s "$here/mix.lua" "$url" > "$work/wrk.txt" 2>&1
wait "$slow" || { echo "serve_load: slow clients: $(cat "$work/slow.json")" >&2; exit 1; }
rss_after=$(rss)
extra=$(curl -s -o /dev/null -w "%{http_code}" -H 'Content-Type: application/json' \
  --data-binary @<(head -c 70000 /dev/zero | tr '\0' ' ') "$url/api/query")

python3 - "$work/wrk.txt" "$work/slow.json" "$rss_before" "$rss_after" "$extra" "$connections" "$seconds" \
  "$rss_warm" <<'PY'
import json, re, sys
text = open(sys.argv[1]).read()
m = re.search(r"^LOAD (.*)$", text, re.M)
if not m:
    sys.exit("serve_load: wrk printed no result:\n" + text)
load = json.loads(m.group(1))
slow = json.load(open(sys.argv[2]))
before, after, warm = int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[8])
oversized, conns, secs = sys.argv[5], sys.argv[6], sys.argv[7]
statuses = {int(k): v for k, v in load["statuses"].items()}
errors = load["connect_errors"] + load["read_errors"] + load["write_errors"] + load["timeouts"]
report = dict(load, connections=int(conns), requests_per_s=load["requests"] / load["seconds"],
              rss_before_kb=before, rss_warm_kb=warm, rss_after_kb=after, slow_clients=slow,
              oversized_status=oversized)
print(json.dumps(report))
print(f"serve_load: {conns} connections, {secs} s: {report['requests_per_s']:.0f} requests/s, "
      f"p50 {load['p50_ms']:.1f} ms, p99 {load['p99_ms']:.1f} ms, max {load['max_ms']:.0f} ms; "
      f"statuses {statuses}; errors {errors}; RSS {before / 1024:.1f} MB, after warm-up "
      f"{warm / 1024:.1f}, after {after / 1024:.1f} MB; "
      f"slow clients cut off after {slow['trickle_closed_max_s']:.1f} s (trickle) / "
      f"{slow['unfinished_closed_max_s']:.1f} s (unfinished body); oversized body -> {oversized}")
bad = []
if errors: bad.append(f"{errors} socket errors or timeouts")
if set(statuses) - {200, 400}: bad.append(f"unexpected statuses {statuses}")
if statuses.get(400, 0) * 8 > load["requests"]: bad.append("more 400s than the malformed share")
if after - warm > 50 * 1024: bad.append(f"RSS grew by {(after - warm) / 1024:.0f} MB over the run")
if oversized != "413": bad.append(f"oversized body answered {oversized}")
if bad:
    sys.exit("serve_load: FAIL: " + "; ".join(bad))
PY
