#!/usr/bin/env bash
# Compares two `build` output folders file by file (every file but report.json, which holds
# timings): exit 0 and "identical" when every byte agrees, else the files that differ, exit 1.
# Used to check that a speed change moved nothing:
#
#   OLD build SCAN --out a; NEW build SCAN --out b; bench/compare_outputs.sh a b
set -euo pipefail
[[ $# -eq 2 && -d "$1" && -d "$2" ]] || { echo "usage: $0 OUT_A OUT_B" >&2; exit 2; }
a=$1 b=$2 bad=0 files=0 shown=0
say() {  # the first 20 differences, then a count
  bad=$((bad + 1))
  if ((shown < 20)); then echo "$1"; shown=$((shown + 1)); fi
}
while IFS= read -r -d '' f; do
  rel=${f#"$a"/}
  files=$((files + 1))
  if [[ ! -f "$b/$rel" ]]; then say "only in $a: $rel"
  elif ! cmp -s "$f" "$b/$rel"; then say "differs: $rel"; fi
done < <(find "$a" -type f ! -name report.json -print0 | sort -z)
while IFS= read -r -d '' f; do
  rel=${f#"$b"/}
  [[ -f "$a/$rel" ]] || say "only in $b: $rel"
done < <(find "$b" -type f ! -name report.json -print0 | sort -z)
if ((bad == 0)); then
  echo "identical: $files files"
  exit 0
fi
((bad > shown)) && echo "… $((bad - shown)) more differences"
exit 1
