#!/usr/bin/env bash
# Tunes the parameters of PCL's ICP point-to-point, ICP point-to-plane, GICP and NDT on validation
# sequences only: a coordinate descent over a documented grid, one set per
# method for all presets, selected by the rule below. pcl_pwclo::tunedBaselineOptions holds the
# result (src/odometry/pcl_baselines.cpp); docs/benchmarks.md, "Tuned baselines", shows the table.
# Run with --help for the options.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh

usage() {
  cat <<EOF
Usage: scripts/tune-baselines.sh [OPTIONS]

Generates validation sequences with seeds used nowhere else (never a test sequence):
  00 urban seed 701, 01 country seed 702, 02 highway seed 703 (--frames each, moving objects),
  and with --with-06 also 06, the project's validation sequence (urban seed 107, as
  scripts/make-synthetic-dataset.sh writes it),
then runs pwclo_odometry (--guess, 1 thread, every parameter given explicitly over
--baseline-params shared) for every configuration tried, evaluates it with pwclo_eval (KITTI
metric on short segments, --lengths / --step) and selects one parameter set per method.

The grid (coordinate descent from the shared set; after each coordinate the best configuration
so far becomes the centre of the next; coordinates in this order, the one that moves the result
most first):
  icp, icp_plane, gicp: max correspondence 1,2,3 m; then voxel 0.25,0.4 m
  ndt:                  resolution 1,2,3 m; then voxel 0.25,0.5 m; then step 0.1,0.3 m
With --refinement also PWCLO-Net's geometric refinement (pwclo_odometry --method pwclo --refine,
the shipped model, 1 thread; row name pwclo-refine), from its former defaults (gicp, 5 iterations,
0.5 m, one pass, voxel 0.25 m, 20 neighbours):
  pwclo-refine:         iterations 5,20,50; then coarse-to-fine first pass 0 (off),1,2 m; then max
                        correspondence 0.5,1 m; then kind gicp,point-to-plane; then voxel 0.25,0.4 m;
                        then neighbours of the covariances / normals 10,20
The iterations and epsilons stay at the shared set's (50, 1e-6; NDT 35, 1e-4), and a maximum
correspondence of 0.5 m (tried for icp: it loses the track on all three sequences from the
identity, 76-107 % t_rel) is not in the grid: 4-5 configurations per method are what this shared
2-core machine gives in about an hour (--grid full adds 0.5 m, iterations 30,50,100, epsilon
1e-6,1e-8, NDT resolution 0.5 m, iterations 35,60 and epsilon 1e-4,1e-6).

The rule (per method, over every configuration tried):
  1. a configuration with t_rel > --lost % on any validation sequence has lost the track there and
     is excluded (if every configuration of a method is excluded, all of them compete, flagged);
  2. score = mean over the sequences of t_rel / t_rel_best + r_rel / r_rel_best, where *_best is
     the lowest value of the method's remaining configurations on that sequence (2.0 = best on
     everything);
  3. the lowest score wins; scores within 0.02 of it are a tie, won by the lowest median time per
     pair (pwclo_eval's pooled median over all pairs).

Options:
  --work DIR        work folder (default work/tune): data/, results/CONFIG/, eval/CONFIG/,
                    tune.csv (every configuration tried), selected.txt, log.txt
  --frames N        frames per validation sequence (default 30)
  --with-06         also sequence 06 (urban seed 107, the training run's validation sequence)
  --refinement      also tune PWCLO-Net's refinement (pwclo-refine above); with --methods '' only it
  --methods LIST    any of PCL's methods (pwclo_odometry --list-methods: icp,icp_plane,gicp,ndt; default all)
  --guess POLICY    identity (default: what the learning-regime tables use) or constant-velocity
  --lengths LIST    segment lengths of the metric (default 10,20,30: the sequences are short)
  --step N          start-frame step of the metric (default 5)
  --lost PCT        t_rel above which a configuration has lost the track (default 20)
  --jobs N          sequences run in parallel, each with one thread (default 1)
  --grid NAME       short (default: the grid above) or full
  -h, --help        this text

Environment: PWCLO_BUILD_DIR (default build) holds pwclo_synth, pwclo_odometry and pwclo_eval.
Finished runs are kept and skipped (delete DIR/results/CONFIG to rerun one).

Example:
  scripts/tune-baselines.sh --work work/tune --frames 30 --jobs 3
EOF
}

build=${PWCLO_BUILD_DIR:-build}
work=work/tune frames=30 with06=0 refinement=0 gridname=short methods="" methods_given=0 guess=identity lengths=10,20,30 step=5 lost=20 jobs=1
value() { if [ $# -lt 2 ] || [ -z "$2" ]; then pwclo_die "$1 needs a value (see --help)"; fi; }
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) usage; exit 0 ;;
    --with-06) with06=1; shift; continue ;;
    --refinement) refinement=1; shift; continue ;;
    --methods) [ $# -ge 2 ] || pwclo_die "--methods needs a value (see --help)" ;;
    --work | --frames | --guess | --lengths | --step | --lost | --jobs | --grid) value "$@" ;;
    *) pwclo_die "unknown argument '$1' (see --help)" ;;
  esac
  case $1 in
    --work) work=$2 ;; --frames) frames=$2 ;; --methods) methods=$2 methods_given=1 ;; --guess) guess=$2 ;;
    --lengths) lengths=$2 ;; --step) step=$2 ;; --lost) lost=$2 ;; --jobs) jobs=$2 ;; --grid) gridname=$2 ;;
  esac
  shift 2
done
[[ $frames =~ ^[0-9]+$ && $frames -ge 10 ]] || pwclo_die "--frames '$frames': give a whole number of frames, at least 10"
[[ $step =~ ^[1-9][0-9]*$ ]] || pwclo_die "--step '$step': give a positive whole number of frames"
[[ $jobs =~ ^[1-9][0-9]*$ ]] || pwclo_die "--jobs '$jobs': give a positive whole number"
[[ $lost =~ ^[0-9]+([.][0-9]+)?$ ]] || pwclo_die "--lost '$lost': give a percentage, e.g. 20"
[[ $gridname == short || $gridname == full ]] || pwclo_die "--grid '$gridname': choose short or full"
[[ $guess == identity || $guess == constant-velocity ]] || pwclo_die "--guess '$guess': choose identity or constant-velocity"
pwclo_require_tools "$build" pwclo_synth pwclo_odometry pwclo_eval
known=$(pwclo_method_names "$build" pcl)  # PCL's methods, as pwclo_odometry --list-methods names them
[ -n "$methods" ] || [ "$methods_given" = 1 ] || methods=$known
[ -z "$methods" ] || pwclo_check_methods --methods "$methods" "$known"
[ -n "$methods" ] || [ "$refinement" = 1 ] || pwclo_die "--methods '': nothing to tune (add --refinement, or name methods)"
families=$methods
[ "$refinement" = 1 ] && families+=${families:+,}pwclo-refine

# ---- validation data (seeds 701-703: used by no other sequence of the project) ----------------
specs=("00 --preset urban --seed 701" "01 --preset country --seed 702" "02 --preset highway --seed 703")
[ "$with06" = 1 ] && specs+=("06 --preset urban --seed 107")
sequences=""
for spec in "${specs[@]}"; do
  read -r s args <<<"$spec"
  sequences+=${sequences:+,}$s
  if [ ! -d "$work/data/sequences/$s/velodyne" ]; then
    echo "generating validation sequence $s ($args, $frames frames)"
    # shellcheck disable=SC2086  # the preset arguments are words
    "$build/pwclo_synth" --out "$work/data" --sequence "$s" --frames "$frames" --threads 1 --quiet $args
  fi
done
mkdir -p "$work/results" "$work/eval"
csv=$work/tune.csv
pwclo_machine_report "$build" >"$work/machine.txt"

# ---- one configuration: run, evaluate, append a CSV row ----------------------------------------
# A configuration is "METHOD key=value ..." with keys v (voxel), c (max correspondence), i
# (iterations), e (epsilon), r (NDT resolution), s (NDT step), ni, ne (NDT iterations, epsilon);
# pwclo-refine's k (gicp | point-to-plane), cc (coarse first pass, m) and n (neighbours) go to the
# last three columns.
config_name() { tr ' =' '_' <<<"$*"; }
config_args() {
  local kv out=()
  if [ "$1" = pwclo-refine ]; then  # keys k (kind), c, cc (coarse first pass), i, v, n of --refine
    out=(--method pwclo --threads 1)
    for kv in "${@:2}"; do
      case ${kv%%=*} in
        k) out+=(--refine) ;; c) out+=(--refine-max-correspondence) ;; cc) out+=(--refine-coarse-correspondence) ;;
        i) out+=(--refine-iterations) ;; v) out+=(--refine-voxel) ;; n) out+=(--refine-neighbours) ;;
      esac
      out+=("${kv#*=}")
    done
    echo "${out[@]}"
    return
  fi
  out=(--method "$1" --baseline-params shared)
  for kv in "${@:2}"; do
    case ${kv%%=*} in
      v) out+=(--voxel) ;; c) out+=(--max-correspondence) ;; i) out+=(--max-iterations) ;; e) out+=(--epsilon) ;;
      r) out+=(--ndt-resolution) ;; s) out+=(--ndt-step) ;; ni) out+=(--ndt-iterations) ;; ne) out+=(--ndt-epsilon) ;;
    esac
    out+=("${kv#*=}")
  done
  echo "${out[@]}"
}
header="method,config,voxel_m,max_correspondence_m,iterations,epsilon,ndt_resolution_m,ndt_step_m,ndt_iterations,ndt_epsilon"
for s in ${sequences//,/ }; do header+=",t_rel_$s,r_rel_$s"; done
header+=",ms_median,refine_kind,refine_coarse_m,refine_neighbours"
[ -f "$csv" ] && [ "$(head -1 "$csv")" = "$header" ] || echo "$header" >"$csv"

evaluate() {
  local name dir args s n=0
  name=$(config_name "$@")
  grep -q "^$1,$name," "$csv" && return 0
  dir=$work/results/$name
  # shellcheck disable=SC2046  # the options are words
  args=$(config_args "$@")
  echo "[$(date -u +%TZ)] $name"
  for s in ${sequences//,/ }; do
    if [ ! -f "$dir/$s.txt" ]; then
      # shellcheck disable=SC2086
      nice -n 10 "$build/pwclo_odometry" $args --dataset "$work/data" \
        --sequence "$s" --out "$dir" --guess "$guess" --quiet >>"$work/log.txt" 2>&1 &
      n=$((n + 1))
      [ $((n % jobs)) = 0 ] && wait
    fi
  done
  wait
  "$build/pwclo_eval" --gt-dir "$work/data" --result-dir "$dir" --sequences "$sequences" --lengths "$lengths" \
    --step "$step" --out "$work/eval/$name" --no-plots >>"$work/log.txt"
  local kv row vals=(- - - - - - - -) extra=(- - -)
  for kv in "${@:2}"; do
    case ${kv%%=*} in
      k) extra[0]=${kv#*=} ;; cc) extra[1]=${kv#*=} ;; n) extra[2]=${kv#*=} ;;
      v) vals[0]=${kv#*=} ;; c) vals[1]=${kv#*=} ;; i) vals[2]=${kv#*=} ;; e) vals[3]=${kv#*=} ;;
      r) vals[4]=${kv#*=} ;; s) vals[5]=${kv#*=} ;; ni) vals[6]=${kv#*=} ;; ne) vals[7]=${kv#*=} ;;
    esac
  done
  row="$1,$name,$(IFS=,; echo "${vals[*]}")"
  for s in ${sequences//,/ }; do
    row+=,$(awk -F, -v s="$s" '$2 == s {printf "%.4f,%.4f", $3, $4}' "$work/eval/$name/metrics.csv")
  done
  row+=,$(awk -F, '$2 == "all" {printf "%.1f", $4}' "$work/eval/$name/timings.csv"),${extra[0]},${extra[1]},${extra[2]}
  echo "$row" >>"$csv"
  echo "  $row"
}

# Scores every configuration of METHOD in tune.csv by the rule (usage text) and prints
# "config score lost ms" lines, best first.
score() {
  awk -F, -v m="$1" -v lost="$lost" -v nseq="$(tr ',' '\n' <<<"$sequences" | wc -l)" '
    NR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; next }
    $1 == m {
      n++; name[n] = $2; ms[n] = $col["ms_median"]; bad[n] = 0
      for (q = 0; q < nseq; ++q) {
        t[n, q] = $(11 + 2 * q); r[n, q] = $(12 + 2 * q)
        if (t[n, q] + 0 > lost + 0) bad[n] = 1
      }
      good += !bad[n]
    }
    END {
      for (k = 1; k <= n; ++k) if (good == 0 || !bad[k])
        for (q = 0; q < nseq; ++q) {
          if (!(q in tbest) || t[k, q] < tbest[q]) tbest[q] = t[k, q]
          if (!(q in rbest) || r[k, q] < rbest[q]) rbest[q] = r[k, q]
        }
      for (k = 1; k <= n; ++k) {
        sc = 0
        for (q = 0; q < nseq; ++q) sc += t[k, q] / (tbest[q] > 0 ? tbest[q] : 1e-9) + r[k, q] / (rbest[q] > 0 ? rbest[q] : 1e-9)
        sc /= nseq
        excluded = (good > 0 && bad[k]) ? 1 : 0
        printf "%s %.4f %d %s %d\n", name[k], sc, excluded, ms[k], bad[k]
      }
    }' "$csv" | sort -k3,3n -k2,2g
}

# The winner of METHOD by the rule: the lowest score, ties (within 0.02) to the faster.
best() {
  score "$1" | awk 'NR == 1 { lo = $2 } $3 == 0 && $2 <= lo + 0.02 { print $4, $1 }' | sort -g | head -1 | cut -d' ' -f2
}

# ---- coordinate descent ------------------------------------------------------------------------
declare -A grid
if [ "$gridname" = full ]; then
  grid[v]="0.25 0.4" grid[c]="0.5 1 2 3" grid[i]="30 50 100" grid[e]="1e-6 1e-8"
  ndt_grid_v="0.25 0.5" grid[r]="0.5 1 2 3" grid[s]="0.1 0.3" grid[ni]="35 60" grid[ne]="1e-4 1e-6"
  icp_keys="c v i e" ndt_keys="r v s ni ne"
else
  grid[v]="0.25 0.4" grid[c]="1 2 3" ndt_grid_v="0.25 0.5" grid[r]="1 2 3" grid[s]="0.1 0.3"
  icp_keys="c v" ndt_keys="r v s"
fi
declare -A refine_grid=([i]="5 20 50" [cc]="0 1 2" [c]="0.5 1" [k]="gicp point-to-plane" [v]="0.25 0.4" [n]="10 20")
for m in ${families//,/ }; do
  if [ "$m" = pwclo-refine ]; then
    keys="i cc c k v n" all="k c cc i v n"
    declare -A cur=([k]=gicp [c]=0.5 [cc]=0 [i]=5 [v]=0.25 [n]=20)
  elif [ "$m" = ndt ]; then
    keys=$ndt_keys all="r v s ni ne"
    declare -A cur=([v]=0.25 [r]=1 [s]=0.1 [ni]=35 [ne]=1e-4)
  else
    keys=$icp_keys all="c v i e"
    declare -A cur=([v]=0.25 [c]=1 [i]=50 [e]=1e-6)
  fi
  for key in $keys; do
    values=${grid[$key]:-}
    [ "$m" = ndt ] && [ "$key" = v ] && values=$ndt_grid_v
    [ "$m" = pwclo-refine ] && values=${refine_grid[$key]}
    for x in $values; do
      cfg=("$m")
      for k in $all; do
        if [ "$k" = "$key" ]; then cfg+=("$k=$x"); else cfg+=("$k=${cur[$k]}"); fi
      done
      evaluate "${cfg[@]}"
    done
    # The best so far becomes the centre of the next coordinate.
    winner=$(best "$m")
    while read -r k x; do cur[$k]=$x; done < <(sed "s/^${m}_//; s/_/ /g" <<<"$winner" | awk '{for (k = 1; k < NF; k += 2) print $k, $(k + 1)}')
    echo "  $m: after ${key}: centre $winner"
  done
  unset cur
done

# ---- report ------------------------------------------------------------------------------------
{
  echo "# scripts/tune-baselines.sh: guess $guess, sequences $sequences ($frames frames), lengths $lengths, step $step, lost above $lost % t_rel"
  for m in ${families//,/ }; do echo "$m $(best "$m")"; done
} >"$work/selected.txt"
echo
echo "== every configuration tried (t_rel % / r_rel deg/100 m per validation sequence; score by the rule; * selected)"
for m in ${families//,/ }; do
  sel=$(best "$m")
  echo
  score "$m" | while read -r name sc _ _ lostflag; do
    row=$(grep "^$m,$name," "$csv")
    printf "%s %-44s score %7.3f %s %s\n" "$([ "$name" = "$sel" ] && echo '*' || echo ' ')" "$name" "$sc" \
      "$(echo "$row" | cut -d, -f11- | awk -F, '{for (k = 1; k < NF - 3; k += 2) printf "%7.2f / %5.2f  ", $k, $(k + 1); printf "%7.1f ms", $(NF - 3)}')" \
      "$(if [ "$lostflag" = 1 ]; then echo '(lost the track)'; fi)"
  done
done
echo
echo "selected (also in $work/selected.txt):"
cat "$work/selected.txt"
echo "every configuration: $csv"
