#!/usr/bin/env bash
# Measures a model on the validation data of every preset, as the shipping rules of
# docs/model-card.md ("Validation and the selection rule") read it:
# urban 06 (segments 10..80 m) and the 60-frame validation sequences of seeds 701-709 (urban
# 701/704/707, country 702/705/708, highway 703/706/709; segments 10, 20, 30 m), each with and
# without the ground alignment and the mean of point-sampling seeds 1 and 2, plus the embedding mask's
# moving / static weight ratio on 06 and on each preset's three 70x sequences. Never a test sequence.
#
# Usage: scripts/validation-suite.sh [options] MODEL OUT_DIR
#   --synth ROOT       the training dataset holding validation sequence 06 (default data/synth)
#   --val ROOT         where the 70x sequences live; missing ones are generated (default data/val70x)
#   --reference DIR    a previous OUT_DIR (e.g. the shipped model's): also write the ratios to it
#                      and the rule's score (OUT_DIR/score.txt)
#   --no-alone         skip the runs without the ground alignment (and the rule's part E3)
# PWCLO_BUILD_DIR (default build) holds pwclo_odometry, pwclo_eval, pwclo_mask_stats, pwclo_synth.
# Writes OUT_DIR/metrics.csv (mode,sequence,preset,t_rel_pct,r_rel_deg_per_100m; each the mean of
# the two seeds), OUT_DIR/mask.csv (set,ratio) and the runs' logs under OUT_DIR/runs.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh

synth=data/synth val=data/val70x reference="" alone=1
args=()
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) pwclo_print_header "$0"; exit 0 ;;
    --synth) synth=${2:?--synth needs a folder}; shift 2 ;;
    --val) val=${2:?--val needs a folder}; shift 2 ;;
    --reference) reference=${2:?--reference needs a folder}; shift 2 ;;
    --no-alone) alone=0; shift ;;
    -*) pwclo_die "unknown option '$1' (see --help)" ;;
    *) args+=("$1"); shift ;;
  esac
done
[ ${#args[@]} -eq 2 ] || pwclo_die "usage: scripts/validation-suite.sh [options] MODEL OUT_DIR (see --help)"
model=${args[0]} out=${args[1]}
build=${PWCLO_BUILD_DIR:-build}
[ -f "$model" ] || pwclo_die "$model: no such model file (give a .pwclo written by pwclo_train or pwclo_swa)"
[ -d "$synth/sequences/06" ] || pwclo_die "$synth/sequences/06: missing; write the dataset with scripts/make-synthetic-dataset.sh $synth, or pass --synth"
if [ -n "$reference" ] && [ ! -f "$reference/metrics.csv" ]; then
  pwclo_die "$reference/metrics.csv: missing; run this script on the reference model first (--reference takes its OUT_DIR)"
fi
pwclo_require_tools "$build" pwclo_odometry pwclo_eval pwclo_mask_stats

# The 70x sequences: name, preset, seed (701-703 first written for the tuning of the PCL baselines).
val_sequences=("00 urban 701" "01 country 702" "02 highway 703" "03 urban 704" "04 country 705"
  "05 highway 706" "06 urban 707" "07 country 708" "08 highway 709")
for entry in "${val_sequences[@]}"; do
  read -r name preset seed <<<"$entry"
  [ -d "$val/sequences/$name" ] && continue
  pwclo_require_tools "$build" pwclo_synth
  echo "writing $val/sequences/$name ($preset, seed $seed, 60 frames)"
  "$build/pwclo_synth" --out "$val" --sequence "$name" --preset "$preset" --seed "$seed" --frames 60 --quiet
done
for entry in "${val_sequences[@]}"; do
  read -r name preset seed <<<"$entry"
  got=$(sed -n 's/^seed = //p' "$val/sequences/$name/synth.txt")
  [ "$got" = "$seed" ] || pwclo_die "$val/sequences/$name/synth.txt: seed $got, expected $seed; move that folder away so that the validation sequence is written"
done

mkdir -p "$out/runs"
echo "mode,sequence,preset,t_rel_pct,r_rel_deg_per_100m" >"$out/metrics.csv"
modes=(ground)
[ "$alone" = 1 ] && modes+=(alone)
# odometry MODE ROOT SEQUENCE SEED: one run into $out/runs/MODE/sSEED.
odometry() {
  local flags=()
  [ "$1" = ground ] && flags=(--ground-alignment)
  "$build/pwclo_odometry" --method pwclo --model "$model" --dataset "$2" --sequence "$3" --guess identity \
    --threads 1 --seed "$4" --quiet --out "$out/runs/$1/s$4_$(basename "$2")" "${flags[@]}" \
    >"$out/runs/$1/odometry_$(basename "$2")_$3_s$4.log" 2>&1 ||
    pwclo_die "pwclo_odometry failed on $2 sequence $3 (log: $out/runs/$1/odometry_$(basename "$2")_$3_s$4.log)"
}
# evaluate MODE ROOT SEQUENCES SEED LENGTHS: prints "sequence,t,r" rows.
evaluate() {
  local dir
  dir="$out/runs/$1/s$4_$(basename "$2")"
  "$build/pwclo_eval" --gt-dir "$2" --result-dir "$dir" --sequences "$3" --lengths "$5" --out "$dir.eval" \
    >"$dir.eval.log" 2>&1 || pwclo_die "pwclo_eval failed (log: $dir.eval.log)"
  awk -F, -v m="$(basename "$dir")" '$1 == m && $2 ~ /^[0-9]+$/ { print $2 "," $3 "," $4 }' "$dir.eval/metrics.csv"
}
# label MODE TABLE: "sequence,t,r" rows of both sampling seeds -> their mean per sequence, as
# "MODE,SEQUENCE,PRESET,t,r" rows in the order first seen; TABLE's "NAME PRESET LABEL" entries
# (space-separated, ";" between entries) give each sequence folder its preset and its label.
label() {
  awk -F, -v m="$1" -v table="$2" '
    BEGIN { n = split(table, rows, ";"); for (i = 1; i <= n; i++) { split(rows[i], f, " "); preset[f[1]] = f[2]; name[f[1]] = f[3] } }
    !($1 in c) { order[++k] = $1 } { t[$1] += $2; r[$1] += $3; c[$1]++ }
    END { for (i = 1; i <= k; i++) { s = order[i]; printf "%s,%s,%s,%.6f,%.6f\n", m, name[s], preset[s], t[s] / c[s], r[s] / c[s] } }'
}
val_table=$(IFS=";"; echo "${val_sequences[*]}")
for mode in "${modes[@]}"; do
  mkdir -p "$out/runs/$mode"
  echo "$(date -u +%H:%M:%S) $mode: 06 and 70x 00-08, point-sampling seeds 1 and 2"
  for seed in 1 2; do
    odometry "$mode" "$synth" 06 "$seed"
    for entry in "${val_sequences[@]}"; do odometry "$mode" "$val" "${entry%% *}" "$seed"; done
  done
  for seed in 1 2; do evaluate "$mode" "$synth" 06 "$seed" 10,20,30,40,50,60,70,80; done |
    label "$mode" "06 urban 06" >>"$out/metrics.csv"
  for seed in 1 2; do evaluate "$mode" "$val" 00-08 "$seed" 10,20,30; done | label "$mode" "$val_table" >>"$out/metrics.csv"
done
echo "$(date -u +%H:%M:%S) mask: 06 and each preset's 70x sequences"
echo "set,ratio" >"$out/mask.csv"
# mask SET ROOT SEQUENCES: the "all" row's moving / static ratio.
mask() {
  "$build/pwclo_mask_stats" --model "$model" --dataset "$2" --sequences "$3" --threads 1 --quiet \
    >"$out/runs/mask_$1.txt" 2>&1 || pwclo_die "pwclo_mask_stats failed (log: $out/runs/mask_$1.txt)"
  awk -v s="$1" '$1 == "all" { print s "," $(NF - 1) }' "$out/runs/mask_$1.txt" >>"$out/mask.csv"
}
mask 06 "$synth" 06
for preset in urban country highway; do  # each preset's 70x sequences together, from the table
  mask "$preset" "$val" "$(printf '%s\n' "${val_sequences[@]}" | awk -v p="$preset" '$2 == p { print $1 }' | paste -sd,)"
done
awk -F, '{ printf "%-7s %-9s %-8s %-10s %s\n", $1, $2, $3, $4, $5 }' "$out/metrics.csv"
awk -F, '{ printf "%-8s %s\n", $1, $2 }' "$out/mask.csv"

[ -n "$reference" ] || exit 0
# The rule's score: a sequence's ratio is the mean of its t_rel and r_rel ratios to the reference's,
# a preset's the mean over its sequences, the score the mean over the three presets.
awk -F, '
  FNR == 1 { next }
  NR == FNR { rt[$1 "," $2] = $4; rr[$1 "," $2] = $5; next }
  ($1 "," $2) in rt {
    q = ($4 / rt[$1 "," $2] + $5 / rr[$1 "," $2]) / 2
    printf "%s sequence %s (%s): t_rel %.3f / %.3f, r_rel %.3f / %.3f, ratio %.3f\n", $1, $2, $3, $4, rt[$1 "," $2], $5, rr[$1 "," $2], q
    sum[$1 "," $3] += q; n[$1 "," $3]++
    if (q > worst[$1]) { worst[$1] = q; worst_at[$1] = $2 }
  }
  END {
    split("ground alone", ms, " ")
    for (k = 1; k <= 2; k++) {
      m = ms[k]
      if (!((m ",urban") in n)) continue
      score = 0; top = 0
      split("urban country highway", presets, " ")
      for (i = 1; i <= 3; i++) {
        p = sum[m "," presets[i]] / n[m "," presets[i]]; score += p / 3
        if (p > top) top = p
        printf "%s preset %s: ratio %.3f\n", m, presets[i], p
      }
      printf "%s score %.3f (worst preset %.3f, worst sequence %.3f at %s)\n", m, score, top, worst[m], worst_at[m]
    }
  }' "$reference/metrics.csv" "$out/metrics.csv" | tee "$out/score.txt"
