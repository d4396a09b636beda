#!/usr/bin/env bash
# Side-by-side timing of `fovea render` binaries (say, two commits' builds)
# on one scene, interleaved run by run so that the machine's drift hits all
# alike; prints the median of each JSON field asked for (default
# ms_context) over the runs, per binary, and each one's ratio to the first.
#   tests/bench/side_by_side.sh [--runs N] [--frames N] [--field F] SCENE BIN...
# Needs X for the GL pass: run it under xvfb-run -a.
set -euo pipefail
runs=5 frames=5 field=ms_context
while [[ $# -gt 0 && $1 == --* ]]; do
  case $1 in
    --runs) runs=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --field) field=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[[ $# -ge 2 ]] || { echo "usage: $0 [--runs N] [--frames N] [--field F] SCENE BIN..." >&2; exit 2; }
scene=$1; shift
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
declare -A times
for ((r = 0; r < runs; ++r)); do
  for ((b = 1; b <= $#; ++b)); do
    json=$("${!b}" render "$scene" --out "$out/frame.png" --json --frames "$frames" 2>/dev/null)
    value=$(grep -o "\"$field\":[0-9.]*" <<<"$json" | cut -d: -f2)
    times[$b]+="$value "
  done
done
first=""
for ((b = 1; b <= $#; ++b)); do
  median=$(tr ' ' '\n' <<<"${times[$b]}" | grep . | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}')
  first=${first:-$median}
  printf '%s\t%s median %.2f ms over %d runs (%s)\tratio to the first %.2f\n' "${!b}" "$field" "$median" "$runs" \
    "${times[$b]% }" "$(awk -v a="$median" -v f="$first" 'BEGIN {print a / f}')"
done
