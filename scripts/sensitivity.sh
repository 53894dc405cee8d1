#!/usr/bin/env bash
# What the network is sensitive to (docs/model-card.md): the model alone (--refine none, identity
# guess, 1 thread) on synthetic twins of the default sequence where one factor changes at a time
# (mount yaw, pitch, roll and height, beam pattern, column density, motion a pair), with and without
# the ground alignment; t_rel / r_rel (pwclo_eval, 10..80 m) and the median and p90 error a pair
# with the end drift (analysis/pair_errors.py). Run with --help for the options.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  cat <<'EOF'
Usage: scripts/sensitivity.sh [--model FILE] [OUT_DIR (default work/sensitivity)]

Writes OUT_DIR/data/NAME (pwclo_synth, urban seed 3701 or country seed 3702, 100 frames; seeds used
nowhere else), OUT_DIR/results/RUN (pwclo_odometry --method pwclo --refine none --threads 1) and
prints one row per run, also written to OUT_DIR/table.txt:
  run  t_rel %  r_rel deg/100 m  t median / p90 a pair cm  r median / p90 a pair deg  end drift %  ms a pair
Finished generations and runs are kept (delete a folder to redo it). The twins:
  ref (HDL-64E at 1.73 m, forward), yaw90, yaw180, pitch5, roll5 (mount angles in degrees),
  h100, h250 (mount height 1.0 / 2.5 m; the *_sh runs give --sensor-height), sparse4 (a quarter of
  the columns), vlp16, vlp32c, hdl32, os164 and os1128 (1.9 m), cref / cyaw180 (country), and
  ref at --stride 3, 5, 10 (0.3, 0.2, 0.1 s between the scans of a pair).
About 15 minutes on the 2-core development machine.
EOF
}

model="" frames=100 out=work/sensitivity
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) usage; exit 0 ;;
    --model) model=$2; shift 2 ;;
    -*) echo "sensitivity.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) out=$1; shift ;;
  esac
done
for tool in pwclo_synth pwclo_odometry pwclo_eval; do
  [ -x "build/$tool" ] || { echo "sensitivity.sh: build/$tool is missing: build first (scripts/test.sh)" >&2; exit 1; }
done
[ -z "$model" ] || [ -f "$model" ] || { echo "sensitivity.sh: --model $model: no such file" >&2; exit 1; }
model_args=()
[ -z "$model" ] || model_args=(--model "$model")

gen() {  # gen NAME PRESET SEED [pwclo_synth options]
  local name=$1 preset=$2 seed=$3
  shift 3
  [ -f "$out/data/$name/poses/00.txt" ] || build/pwclo_synth --out "$out/data/$name" --sequence 00 \
    --frames "$frames" --preset "$preset" --seed "$seed" --threads 2 --quiet "$@" >/dev/null
}
run() {  # run DATA RUN [pwclo_odometry options]
  local data=$1 res=$2
  shift 2
  mkdir -p "$out/results/$res"
  [ -f "$out/results/$res/00_summary.txt" ] || build/pwclo_odometry --method pwclo --refine none --threads 1 \
    "${model_args[@]}" --dataset "$out/data/$data" --sequence 00 --out "$out/results/$res" --quiet "$@" >/dev/null
  echo "$data $res" >>"$out/runs.txt"
}
row() {  # row DATA RUN [STRIDE]
  local data=$1 res=$2 stride=${3:-1} dir=$out/results/$2 gt=$out/data/$1/poses/00.txt
  build/pwclo_eval --gt-dir "$out/data/$data" --sequences 00 --result-dir "$dir" --gt-stride "$stride" \
    --lengths 10,20,30,40,50,60,70,80 --out "$dir/eval" --no-plots >/dev/null
  awk -v s="$stride" '(NR - 1) % s == 0' "$gt" >"$dir/gt_strided.txt"
  python3 - "$dir" "$res" <<'PY'
import json, subprocess, sys
d, name = sys.argv[1], sys.argv[2]
seq = json.load(open(d + "/eval/metrics.json"))["methods"][0]["sequences"][0]
pairs = subprocess.run(["python3", "analysis/pair_errors.py", d + "/gt_strided.txt", d + "/00.txt"],
                       capture_output=True, text=True, check=True).stdout.split("\n")[1].split()[1:]
ms = next(l.split()[1] for l in open(d + "/00_summary.txt") if l.startswith("ms_per_pair_median"))
print("%-12s %7.2f %7.2f   %6.1f / %6.1f   %5.2f / %5.2f   %6.1f   %6s" % (
    name, seq["t_rel_pct"], seq["r_rel_deg_per_100m"], float(pairs[0]), float(pairs[1]),
    float(pairs[2]), float(pairs[3]), float(pairs[4]), ms))
PY
}

mkdir -p "$out"
: >"$out/runs.txt"
U=(urban 3701) C=(country 3702)
gen ref "${U[@]}"
gen yaw90 "${U[@]}" --mount-yaw 90
gen yaw180 "${U[@]}" --mount-yaw 180
gen pitch5 "${U[@]}" --mount-pitch 5
gen roll5 "${U[@]}" --mount-roll 5
gen h100 "${U[@]}" --mount-height 1.0
gen h250 "${U[@]}" --mount-height 2.5
gen sparse4 "${U[@]}" --azimuth-steps 520
gen vlp16 "${U[@]}" --sensor vlp16
gen vlp32c "${U[@]}" --sensor vlp32c
gen hdl32 "${U[@]}" --sensor hdl32
gen os164 "${U[@]}" --sensor os1-64 --mount-height 1.9
gen os1128 "${U[@]}" --sensor os1-128 --mount-height 1.9
gen cref "${C[@]}"
gen cyaw180 "${C[@]}" --mount-yaw 180
for n in ref yaw90 yaw180 pitch5 roll5 sparse4 vlp16 vlp32c hdl32 cref cyaw180; do
  run $n $n
  run $n "${n}_ga" --ground-alignment
done
run h100 h100
run h100 h100_sh --sensor-height 1.0
run h250 h250
run h250 h250_sh --sensor-height 2.5
run os164 os164
run os164 os164_sh --sensor-height 1.9
run os164 os164_sh_ga --sensor-height 1.9 --ground-alignment
run os1128 os1128_sh --sensor-height 1.9
for s in 3 5 10; do run ref "ref_s$s" --stride $s; done

{
  printf '%-12s %7s %7s   %-15s   %-13s   %6s   %6s\n' run t_rel r_rel "t pair cm" "r pair deg" "drift" "ms"
  while read -r data res; do
    stride=1
    case $res in ref_s*) stride=${res#ref_s} ;; esac
    row "$data" "$res" "$stride"
  done <"$out/runs.txt"
} | tee "$out/table.txt"
