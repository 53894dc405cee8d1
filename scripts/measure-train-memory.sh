#!/usr/bin/env bash
# Peak RSS of pwclo_train per batch size (the issue's memory report): a few steps of each batch size
# on one training sequence, then the peak_rss_mib column of train_log.csv.
# Usage: scripts/measure-train-memory.sh DATA_ROOT [num_points (default 2048)] [batch sizes (default "1 2 4 8 16")]
set -euo pipefail
cd "$(dirname "$0")/.."
root=${1:?"usage: $0 DATA_ROOT [num_points] [batch sizes]  (DATA_ROOT: a KITTI-layout root with sequences/00 and poses/00.txt)"}
n=${2:-2048}
sizes=${3:-"1 2 4 8 16"}
[ -d "$root/sequences/00" ] || { echo "$0: $root/sequences/00 not found: give a dataset root (scripts/make-synthetic-dataset.sh writes one)" >&2; exit 2; }
[ -x build/pwclo_train ] || { echo "$0: build/pwclo_train not built: run scripts/test.sh or ninja -C build pwclo_train" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-8s %-6s %-14s\n" "points" "batch" "peak_rss_mib"
for b in $sizes; do
  build/pwclo_train --dataset "$root" --train 00 --num-points "$n" --batch-size "$b" --steps 3 --log-every 1 \
    --checkpoint-every 1000 --validate-every 0 --workers 1 --out "$tmp/b$b" --quiet > "$tmp/b$b.log" 2>&1 \
    || { echo "$0: pwclo_train failed for batch $b:" >&2; tail -5 "$tmp/b$b.log" >&2; exit 1; }
  # last row: ...,peak_rss_mib (samples/s of 3 steps says nothing: not reported)
  last=$(tail -1 "$tmp/b$b/train_log.csv")
  printf "%-8s %-6s %-14s\n" "$n" "$b" "${last##*,}"
done
