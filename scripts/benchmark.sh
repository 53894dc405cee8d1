#!/usr/bin/env bash
# The comparison of docs/benchmarks.md in one command: every method on the same sequences, the
# KITTI metric and the time per frame pair in one table (PWCLO-Net's Table 1 layout), plots, the
# thread sweep of PWCLO-Net, both of its guess policies, ablation models, micro-benchmarks.
# Run with --help for the options.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh

usage() {
  cat <<EOF
Usage: scripts/benchmark.sh [OPTIONS]

Runs pwclo_odometry for every method on the same sequences (scans pre-loaded; scan-to-scan),
then pwclo_eval, and prints one row per method: t_rel [%] / r_rel [deg/100 m] per sequence and
their mean, ms per frame pair over all pairs (median, p90, p99, max), peak memory, threads and
initial guess. PWCLO-Net runs once per guess policy, thread count and refinement (rows
pwclo-id-tN, pwclo-cv-tN, pwclo-id-tN-gicp ...); PCL 1.13's ICP, ICP point-to-plane, GICP and NDT
are single-threaded (threads 1), with their tuned parameter sets (rows icp, ...) and/or the shared
one (rows icp-shared, ...).
Finished runs are kept and skipped when the command is run again (see --force).

Data (default: the synthetic held-out test sequences 07-10 with moving objects, generated into
OUT/data):
  --data ROOT          a dataset in KITTI layout: ROOT/sequences/NN/velodyne/*.bin and
                       ROOT/poses/NN.txt (e.g. KITTI odometry's dataset/ folder for 07-10)
  --generate           write the synthetic test sequences (07-10 only) into ROOT where missing
  --sequences LIST     comma-separated sequences (default 07,08,09,10)
  --frames N           frames per generated sequence (default 120; existing data is used whole)
  --stride N           every N-th scan of each sequence (a lower frame rate; the ground truth is
                       subsampled the same way: pwclo_odometry --stride, pwclo_eval --gt-stride;
                       default 1)

Methods:
  --methods LIST       any of pwclo_odometry --list-methods: pwclo,icp,icp_plane,gicp,ndt (default all)
  --model FILE         PWCLO-Net weight file (default models/pwclo_default.pwclo)
  --threads LIST       PWCLO-Net's thread sweep (default 1..all cores: $(seq -s, 1 "$(nproc)"))
  --guesses LIST       PWCLO-Net's initial guess policies (default identity,constant-velocity)
  --refine LIST        PWCLO-Net's refinements after the network, any of
                       none,ground,ground-mirror,point-to-plane,gicp (default none; rows
                       pwclo-id-t1-gicp ... for the others; ground: pitch, roll and height from
                       the road planes, pwclo_odometry --ground-alignment; ground-mirror: that and
                       the mirror-averaged rotation, --mirror-average-rotation)
  --pcl-guess POLICY   the guess of PCL's methods (default constant-velocity)
  --baseline-params LIST
                       the PCL methods' parameter sets, any of tuned,shared (default tuned: one set
                       per method from scripts/tune-baselines.sh; shared: one set for all, rows
                       icp-shared ...; docs/benchmarks.md, "Tuned baselines")
  --ablation NAME=FILE an extra PWCLO-Net row pwclo-NAME with model FILE (Table 3 ablations,
                       e.g. no_mask=runs/ablate_no_mask/best.pwclo); repeatable; runs with the
                       first guess policy and the largest thread count

Evaluation and output:
  --out DIR            output folder (default work/bench): results/ROW/NN.{txt,tum,_timings.csv,
                       _summary.txt}, eval/ (pwclo_eval: table.txt, table.md, CSV, JSON, plots/
                       with traj_NN.png and time_NN.png), machine.txt (CPU, versions, flags),
                       runs.log (one line per run: wall time, load before and after), micro/
  --lengths LIST       segment lengths in metres (default: 10,20,...,80 when every sequence is
                       synthetic, else pwclo_eval's: KITTI's 100..800)
  --step N             start-frame step of the metric (default pwclo_eval's: 10)
  --micro              also run build/benchmarks/bench_align (every method: cold, repeated,
                       reuse; 5 repetitions, medians) and bench_pwclo_forward (1 and all threads)
  --docs DIR           copy table.md, table.txt, the trajectory and time plots, machine.txt,
                       runs.log (wall time and load of every run) and the micro-benchmark
                       output into DIR (e.g. docs/benchmarks)
  --force              rerun every run even when its results exist
  -h, --help           this text

Environment: PWCLO_BUILD_DIR (default build) holds the tools.

Examples:
  scripts/benchmark.sh                                  # synthetic 07-10, 120 frames each
  scripts/benchmark.sh --data /data/kitti/dataset --out runs/kitti --model my.pwclo
  scripts/benchmark.sh --micro --docs docs/benchmarks   # what docs/benchmarks.md shows
  scripts/benchmark.sh --baseline-params tuned,shared --refine none,gicp --stride 2 --out work/bench_5hz
EOF
}

build=${PWCLO_BUILD_DIR:-build}
data="" out=work/bench model=models/pwclo_default.pwclo frames=120 sequences=07,08,09,10
methods="" threads=$(seq -s, 1 "$(nproc)") guesses=identity,constant-velocity
pcl_guess=constant-velocity lengths="" step="" generate=0 micro=0 docs="" force=0 stride=1 refines=none
baseline_params=tuned
ablations=()

value() { if [ $# -lt 2 ] || [ -z "$2" ]; then pwclo_die "$1 needs a value (see --help)"; fi; }
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) usage; exit 0 ;;
    --generate) generate=1; shift; continue ;;
    --micro) micro=1; shift; continue ;;
    --force) force=1; shift; continue ;;
    --data | --out | --model | --frames | --sequences | --methods | --threads | --guesses | --pcl-guess | \
      --ablation | --lengths | --step | --docs | --stride | --refine | --baseline-params) value "$@" ;;
    *) pwclo_die "unknown argument '$1' (see --help)" ;;
  esac
  case $1 in
    --data) data=$2 ;;
    --out) out=$2 ;;
    --model) model=$2 ;;
    --frames) frames=$2 ;;
    --sequences) sequences=$2 ;;
    --methods) methods=$2 ;;
    --threads) threads=$2 ;;
    --guesses) guesses=$2 ;;
    --pcl-guess) pcl_guess=$2 ;;
    --ablation) ablations+=("$2") ;;
    --lengths) lengths=$2 ;;
    --step) step=$2 ;;
    --docs) docs=$2 ;;
    --stride) stride=$2 ;;
    --refine) refines=$2 ;;
    --baseline-params) baseline_params=$2 ;;
  esac
  shift 2
done

# ---- check every argument before anything runs ------------------------------------------------
list() { tr ',' ' ' <<<"$1"; }
[[ $frames =~ ^[0-9]+$ && $frames -ge 2 ]] || pwclo_die "--frames '$frames': give a whole number of frames, at least 2"
[[ -z $step || $step =~ ^[1-9][0-9]*$ ]] || pwclo_die "--step '$step': give a positive whole number of frames"
[[ $stride =~ ^[1-9][0-9]*$ ]] || pwclo_die "--stride '$stride': give a positive whole number (2: every 2nd scan)"
for r in $(list "$refines"); do
  [[ $r == none || $r == ground || $r == ground-mirror || $r == point-to-plane || $r == gicp ]] ||
    pwclo_die "--refine: unknown refinement '$r'; choose from none,ground,ground-mirror,point-to-plane,gicp"
done
for p in $(list "$baseline_params"); do
  [[ $p == tuned || $p == shared ]] || pwclo_die "--baseline-params: unknown parameter set '$p'; choose from tuned,shared"
done
for s in $(list "$sequences"); do
  [[ $s =~ ^[0-9]{2}$ ]] || pwclo_die "--sequences: '$s' is not a sequence name (two digits, e.g. 07,08,09,10)"
done
max_threads=0
for t in $(list "$threads"); do
  [[ $t =~ ^[1-9][0-9]*$ ]] || pwclo_die "--threads: '$t' is not a positive thread count (e.g. 1,2)"
  [ "$t" -gt "$max_threads" ] && max_threads=$t
done
[ "$max_threads" -gt 0 ] || pwclo_die "--threads: give at least one thread count"
for g in $(list "$guesses") $pcl_guess; do
  [[ $g == identity || $g == constant-velocity ]] || pwclo_die "guess policy '$g': choose identity or constant-velocity"
done
first_guess=$(list "$guesses" | awk '{print $1}')
[ -n "$first_guess" ] || pwclo_die "--guesses: give at least one policy"
for a in "${ablations[@]}"; do
  name=${a%%=*} file=${a#*=}
  [[ $a == *=* && $name =~ ^[A-Za-z0-9_]+$ ]] || pwclo_die "--ablation '$a': give NAME=FILE, NAME of letters, digits and _ (e.g. no_mask=runs/no_mask/best.pwclo)"
  [ -f "$file" ] || pwclo_die "--ablation $name: model $file: no such file (train the ablation model first: docs/benchmarks.md, ablations)"
done

if [ -z "$data" ]; then
  data=$out/data generate=1
elif [ ! -d "$data" ] && [ "$generate" = 0 ]; then
  pwclo_die "--data $data: no such folder. Give a dataset root in KITTI layout ($data/sequences/NN/velodyne/*.bin, $data/poses/NN.txt), or add --generate to write the synthetic test sequences 07-10 there"
fi
tools=(pwclo_odometry pwclo_eval)
[ "$generate" = 1 ] && tools+=(pwclo_synth)
[ "$micro" = 1 ] && tools+=(benchmarks/bench_align benchmarks/bench_pwclo_forward)
pwclo_require_tools "$build" "${tools[@]}"
known=$(pwclo_method_names "$build")
[ -n "$methods" ] || methods=$known
pwclo_check_methods --methods "$methods" "$known"
run_pwclo=0
[[ ",$methods," == *",pwclo,"* ]] && run_pwclo=1
if [ "$run_pwclo" = 1 ] && [ ! -f "$model" ]; then
  pwclo_die "--model $model: no such file. Give a PWCLO-Net weight file (.pwclo; pwclo_train writes best.pwclo and final.pwclo), or leave pwclo out of --methods"
fi

# ---- data --------------------------------------------------------------------------------------
synthetic=1
for s in $(list "$sequences"); do
  if [ ! -d "$data/sequences/$s/velodyne" ]; then
    if [ "$generate" = 0 ]; then
      pwclo_die "$data/sequences/$s/velodyne: missing. Give a KITTI-layout root that has sequence $s, choose other --sequences, or add --generate (synthetic 07-10)"
    fi
    args=$(pwclo_test_sequence_args "$s") ||
      pwclo_die "sequence $s: only the test sequences 07-10 can be generated here; write others with build/pwclo_synth --out $data --sequence $s"
    echo "generating synthetic test sequence $s ($frames frames) in $data"
    # shellcheck disable=SC2086  # the preset arguments are words
    "$build/pwclo_synth" --out "$data" --sequence "$s" --frames "$frames" --quiet $args
  fi
  [ -f "$data/poses/$s.txt" ] ||
    pwclo_die "$data/poses/$s.txt: no ground truth for sequence $s (KITTI has it for 00-10 only); choose other --sequences"
  [ -f "$data/sequences/$s/synth.txt" ] || synthetic=0
  n=$(find "$data/sequences/$s/velodyne" -name '*.bin' | wc -l)
  [ "$generate" = 1 ] && [ "$n" != "$frames" ] &&
    echo "note: $data/sequences/$s has $n frames (not --frames $frames): it is used whole; delete it to regenerate"
done
if [ -z "$lengths" ] && [ "$synthetic" = 1 ]; then lengths=10,20,30,40,50,60,70,80; fi

# ---- the rows of the table: NAME METHOD GUESS THREADS MODEL [OPTIONS] -------------------------
rows=()
short() { [ "$1" = identity ] && echo id || echo cv; }
for m in $(list "$methods"); do
  if [ "$m" = pwclo ]; then
    for r in $(list "$refines"); do
      suffix="" && [ "$r" != none ] && suffix=-$r
      for g in $(list "$guesses"); do
        case $r in
          ground) options="--refine none --ground-alignment" ;;
          ground-mirror) options="--refine none --ground-alignment --mirror-average-rotation" ;;
          *) options="--refine $r" ;;
        esac
        for t in $(list "$threads"); do rows+=("pwclo-$(short "$g")-t$t$suffix pwclo $g $t $model $options"); done
      done
    done
  else
    for p in $(list "$baseline_params"); do
      suffix="" && [ "$p" = shared ] && suffix=-shared
      rows+=("$m$suffix $m $pcl_guess 1 - --baseline-params $p")
    done
  fi
done
for a in "${ablations[@]}"; do rows+=("pwclo-${a%%=*} pwclo $first_guess $max_threads ${a#*=}"); done

mkdir -p "$out/results"
machine=$(pwclo_machine_report "$build")
echo "$machine"
echo

# ---- odometry ----------------------------------------------------------------------------------
total=$((${#rows[@]} * $(list "$sequences" | wc -w)))
k=0 start=$SECONDS
for row in "${rows[@]}"; do
  read -r name method guess nthreads weights options <<<"$row"
  for s in $(list "$sequences"); do
    k=$((k + 1))
    dir=$out/results/$name
    if [ "$force" = 0 ] && [ -f "$dir/$s.txt" ] && [ -f "$dir/${s}_timings.csv" ]; then
      echo "[$k/$total] $name $s: done before, kept ($dir; --force reruns)"
      continue
    fi
    read -r -a extra <<<"${options:-}"
    [ "$method" = pwclo ] && extra+=(--model "$weights" --threads "$nthreads")
    [ "$stride" != 1 ] && extra+=(--stride "$stride")
    echo "[$k/$total] $name $s ($((SECONDS - start)) s so far)"
    pwclo_timed_run "$out/runs.log" "$name" "$s" "$build/pwclo_odometry" --method "$method" --dataset "$data" \
      --sequence "$s" --out "$dir" --guess "$guess" --quiet "${extra[@]}"
    ran=1
  done
done
# The machine behind the timings: written by the invocation that ran something, kept otherwise.
if [ "${ran:-0}" = 1 ] || [ ! -f "$out/machine.txt" ]; then echo "$machine" >"$out/machine.txt"; fi

# ---- the table and the plots -------------------------------------------------------------------
dirs=()
for row in "${rows[@]}"; do dirs+=(--result-dir "$out/results/${row%% *}"); done
eval_args=(--gt-dir "$data" "${dirs[@]}" --sequences "$sequences" --out "$out/eval" --gt-stride "$stride")
[ -n "$lengths" ] && eval_args+=(--lengths "$lengths")
[ -n "$step" ] && eval_args+=(--step "$step")
echo
"$build/pwclo_eval" "${eval_args[@]}" >"$out/eval.log"
echo "== The comparison (PCL 1.13's ICP, ICP point-to-plane, GICP and NDT are single-threaded)"
echo
cat "$out/eval/table.md"
echo
echo "full tables: $out/eval/table.txt; plots: $out/eval/plots/traj_NN.png (trajectories), time_NN.png (time per pair)"

# ---- micro-benchmarks --------------------------------------------------------------------------
if [ "$micro" = 1 ]; then
  mkdir -p "$out/micro"
  echo; echo "== bench_align: one pair, every method, cold / repeated / reuse (medians of 5 repetitions)"
  PWCLO_MODEL=$model PWCLO_BENCH_DATA=$out/micro/data "$build/benchmarks/bench_align" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true --benchmark_out="$out/micro/bench_align.json" \
    --benchmark_out_format=json | tee "$out/micro/bench_align.txt"
  for t in 1 "$max_threads"; do
    echo; echo "== bench_pwclo_forward --threads $t (the full paper network, N = 8192)"
    "$build/benchmarks/bench_pwclo_forward" --threads "$t" --repeats 5 | tee "$out/micro/bench_pwclo_forward_t$t.txt"
    [ "$max_threads" = 1 ] && break
  done
fi

if [ -n "$docs" ]; then
  mkdir -p "$docs"
  cp "$out/eval/table.md" "$out/eval/table.txt" "$out/machine.txt" "$docs/"
  [ -f "$out/runs.log" ] && cp "$out/runs.log" "$docs/"
  cp "$out/eval/plots/"traj_*.png "$out/eval/plots/"time_*.png "$docs/" 2>/dev/null ||
    echo "note: no PNG plots to copy (is gnuplot installed? apt-get install gnuplot-nox)"
  [ -d "$out/micro" ] && cp "$out/micro/"*.txt "$docs/"
  echo "copied the table, plots and machine report to $docs/"
fi
echo "done in $((SECONDS - start)) s"
