#!/usr/bin/env bash
# The generalisation table of docs/experiments.md ("A mixture of sensors"): a model trained on a
# mixture of sensors with one sensor held out, evaluated on that held-out sensor and on the sensors it was trained on,
# beside a second model (e.g. the shipped single-sensor one) and PCL's GICP and NDT. Generates the
# held-out test sequences (seeds 901-912, used nowhere else) into DATA_ROOT where missing, runs
# pwclo_odometry (identity guess, 1 thread) and pwclo_eval, and writes the table as Markdown and
# CSV with summary rows: the first model's mean on the held-out sensor, its mean on the others and
# the ratio (the goal: within 1.5x). Run with --help for the options.
set -euo pipefail
caller=$PWD invocation=$*
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh

# The test sequences: one urban (mount 1.8 m) and one parking (mount 1.0 m) per sensor, each with
# its own seed; the sequence folder is named after the seed. SENSOR SCENE SEED MOUNT_M.
catalogue=(
  "hdl64 urban 901 1.8" "hdl64 parking 902 1.0"
  "hdl32 urban 903 1.8" "hdl32 parking 904 1.0"
  "vlp16 urban 905 1.8" "vlp16 parking 906 1.0"
  "vlp32c urban 907 1.8" "vlp32c parking 908 1.0"
  "os1-64 urban 909 1.8" "os1-64 parking 910 1.0"
  "os1-128 urban 911 1.8" "os1-128 parking 912 1.0"
)
all_sensors="hdl64 hdl32 vlp16 vlp32c os1-64 os1-128"
scenes="urban parking"

usage() {
  cat <<EOF
Usage: scripts/sensor-generalisation.sh [OPTIONS] DATA_ROOT OUT_DIR MODEL [MODEL2]

The generalisation table of docs/experiments.md ("A mixture of sensors"). MODEL is the model trained on the
mixture of sensors with the held-out sensor left out (PWCLO_MIXTURE_HOLDOUT, docs/synthetic-data.md);
MODEL2 (optional) a model to show beside it, e.g. the shipped single-sensor (HDL-64E) model
models/pwclo_default.pwclo. Either may be written NAME=FILE to name its column (default names:
mixture and single; letters, digits, _ and -).

1. Writes the test sequences into DATA_ROOT where missing (build/pwclo_synth, --threads 1): per
   sensor one urban sequence (mount 1.8 m) and one parking sequence (mount 1.0 m), no pitch, with
   moving objects; folder = seed:
$(for e in "${catalogue[@]}"; do read -r s p seed h <<<"$e"; printf '     %-8s %-8s seed %s  mount %s m\n' "$s" "$p" "$seed" "$h"; done)
   Seeds 901-912 are used nowhere else (not in training, validation or any other test). An
   existing sequence is used as it is after checking its synth.txt (sensor, preset, seed, mount).
2. Runs pwclo_odometry on each sequence, guess identity: PWCLO-Net with each model (--threads 1,
   --sensor-height from the sequence's synth.txt: the ground cut 0.55 m above the road) and the
   PCL methods (--baseline-params tuned when this build's pwclo_odometry lists that flag, else its
   shared parameters; see --pcl-args). Finished runs are kept (see --force).
3. pwclo_eval per scene, on segment lengths that fit the sequences: u, 2u, ..., 8u metres with u
   the largest of 0.1, 0.2, 0.5, 1, 2, 5, 10, ... m at most the scene's shortest ground-truth path
   / 8.5 (10..80 m, scripts/benchmark.sh's synthetic lengths, once the paths exceed 85 m; 100
   frames: urban ~5..40 m, parking ~2..16 m), so that every sequence has records at every length.
4. Prints and writes OUT_DIR/generalisation.md and generalisation.csv (rows sensor x scene;
   t_rel % and r_rel deg/100 m per model and method) and summary.csv: per column the mean over
   the held-out sensor's sequences, the mean over the in-distribution sensors' sequences and their
   ratio, overall and per scene; and whether MODEL's ratios are within --max-ratio.

Options:
  --heldout SENSOR     the sensor MODEL never saw (default vlp32c); one of: ${all_sensors// /, }
  --sensors LIST       the in-distribution sensors, comma-separated (default: hdl64, hdl32, vlp16,
                       vlp32c and os1-64 less the held-out one)
  --frames N           frames per generated sequence (default 100; existing data is used whole)
  --pcl-methods LIST   PCL methods, any of icp,icp_plane,gicp,ndt, or none (default gicp,ndt)
  --pcl-args ARGS      extra pwclo_odometry flags for the PCL methods, one string, e.g.
                       "--voxel 0.1 --max-correspondence 0.5" (default none)
  --urban-lengths LIST, --parking-lengths LIST
                       segment lengths in metres of that scene (default: chosen as in 3.)
  --step N             start-frame step of the metric (default 10; for short sequences try 5)
  --max-ratio X        the done-when bound of the summary (default 1.5)
  --build DIR          the folder that holds the tools (default \$PWCLO_BUILD_DIR, else build/ of
                       the repository)
Paths on the command line are relative to the current folder; PWCLO_BUILD_DIR to the repository.
  --force              rerun odometry even where its results exist
  -h, --help           this text

Output in OUT_DIR: generalisation.md, generalisation.csv, summary.csv, results/NAME/SEQ.{txt,tum,
_timings.csv,_summary.txt} (NAME: pwclo-<model name>, gicp, ndt, ...), eval/urban and
eval/parking (pwclo_eval: table.md with the time per pair, metrics.csv, plots), machine.txt,
runs.log (wall time and load per run), commands.txt (every command run).

Each process uses one thread (OMP_NUM_THREADS defaults to 1); one runs at a time. On a shared
machine: nice -n 10 scripts/sensor-generalisation.sh ...

Example (the lead's run: mixture model with the VLP-32C held out, beside the shipped model):
  nice -n 10 scripts/sensor-generalisation.sh /work/data/gen-test runs/gen-vlp32c \\
    mixture=runs/mixture/best.pwclo single=models/pwclo_default.pwclo
EOF
}

build=${PWCLO_BUILD_DIR:-build}
heldout=vlp32c sensors="" frames=100 pcl_methods=gicp,ndt pcl_args="" step="" max_ratio=1.5 force=0
declare -A lengths_of=([urban]="" [parking]="")
positional=()

# Paths given on the command line are the caller's (relative to where the script was started).
abs() { case $1 in /*) echo "$1" ;; *) echo "$caller/$1" ;; esac; }
value() { if [ $# -lt 2 ] || [ -z "$2" ]; then pwclo_die "$1 needs a value (see --help)"; fi; }
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) usage; exit 0 ;;
    --force) force=1; shift; continue ;;
    --heldout | --sensors | --frames | --pcl-methods | --pcl-args | --urban-lengths | --parking-lengths | \
      --step | --max-ratio | --build) value "$@" ;;
    --) shift; positional+=("$@"); break ;;
    -*) pwclo_die "unknown option '$1' (see --help)" ;;
    *) positional+=("$1"); shift; continue ;;
  esac
  case $1 in
    --heldout) heldout=$2 ;;
    --sensors) sensors=$2 ;;
    --frames) frames=$2 ;;
    --pcl-methods) pcl_methods=$2 ;;
    --pcl-args) pcl_args=$2 ;;
    --urban-lengths) lengths_of[urban]=$2 ;;
    --parking-lengths) lengths_of[parking]=$2 ;;
    --step) step=$2 ;;
    --max-ratio) max_ratio=$2 ;;
    --build) build=$(abs "$2") ;;
  esac
  shift 2
done

# ---- check every argument before anything runs ------------------------------------------------
if [ ${#positional[@]} -lt 3 ] || [ ${#positional[@]} -gt 4 ]; then
  pwclo_die "give DATA_ROOT OUT_DIR MODEL [MODEL2] (got ${#positional[@]} positional argument(s); see --help)"
fi
data=$(abs "${positional[0]}") out=$(abs "${positional[1]}")
list() { tr ',' ' ' <<<"$1"; }
is_sensor() { [[ " $all_sensors " == *" $1 "* ]]; }
is_sensor "$heldout" || pwclo_die "--heldout '$heldout': not a sensor; choose one of ${all_sensors// /, }"
if [ -z "$sensors" ]; then
  for s in hdl64 hdl32 vlp16 vlp32c os1-64; do [ "$s" = "$heldout" ] || sensors="$sensors${sensors:+,}$s"; done
fi
in_dist=()
for s in $(list "$sensors"); do
  is_sensor "$s" || pwclo_die "--sensors: '$s' is not a sensor; choose from ${all_sensors// /, }"
  [ "$s" != "$heldout" ] || pwclo_die "--sensors: $s is the held-out sensor (--heldout); list the sensors the model was trained on"
  [[ " ${in_dist[*]} " != *" $s "* ]] || pwclo_die "--sensors: $s is listed twice"
  in_dist+=("$s")
done
[ ${#in_dist[@]} -ge 1 ] || pwclo_die "--sensors: give at least one in-distribution sensor"
[[ $frames =~ ^[0-9]+$ && $frames -ge 12 ]] ||
  pwclo_die "--frames '$frames': give a whole number of frames, at least 12 (the metric starts a segment every --step frames)"
[[ -z $step || $step =~ ^[1-9][0-9]*$ ]] || pwclo_die "--step '$step': give a positive whole number of frames"
[[ $max_ratio =~ ^[0-9]+([.][0-9]+)?$ ]] || pwclo_die "--max-ratio '$max_ratio': give a positive number, e.g. 1.5"
for scene in $scenes; do
  l=${lengths_of[$scene]}
  [ -z "$l" ] || [[ $l =~ ^[0-9]+([.][0-9]+)?(,[0-9]+([.][0-9]+)?)*$ ]] ||
    pwclo_die "--$scene-lengths '$l': give comma-separated lengths in metres, e.g. 2,4,6,8"
done
model_names=() model_files=()
for ((i = 2; i < ${#positional[@]}; i++)); do
  arg=${positional[$i]}
  if [[ $arg == *=* ]]; then
    name=${arg%%=*} file=$(abs "${arg#*=}")
  else
    name=$([ "$i" = 2 ] && echo mixture || echo single) file=$(abs "$arg")
  fi
  [[ $name =~ ^[A-Za-z0-9_-]+$ ]] || pwclo_die "model '$arg': the name '$name' may hold letters, digits, _ and - only (NAME=FILE)"
  [ -f "$file" ] || pwclo_die "model '$arg': $file: no such file. Give a PWCLO-Net weight file (.pwclo; pwclo_train writes best.pwclo and final.pwclo, pwclo_swa an average)"
  [[ " ${model_names[*]} " != *" $name "* ]] || pwclo_die "two models are named '$name': name them NAME=FILE"
  model_names+=("$name") model_files+=("$file")
done
pwclo_require_tools "$build" pwclo_synth pwclo_odometry pwclo_eval
known=$(pwclo_method_names "$build" pcl)  # PCL's methods, as pwclo_odometry --list-methods names them
pcl=()
if [ "$pcl_methods" != none ]; then
  pwclo_check_methods --pcl-methods "$pcl_methods" "$known" "(or none)"
  for m in $(list "$pcl_methods"); do [[ " ${pcl[*]} " != *" $m "* ]] && pcl+=("$m"); done
fi
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

# The PCL parameters: the tuned ones where this build has them.
pcl_flags=()
# (The help text in a variable: `--help | grep -q` fails under pipefail when grep stops early.)
odometry_help=$("$build/pwclo_odometry" --help 2>/dev/null || true)
if [[ $odometry_help == *--baseline-params* ]]; then
  pcl_flags=(--baseline-params tuned) pcl_params="tuned (--baseline-params tuned)"
else
  pcl_params="pwclo_odometry's shared ones (this build has no --baseline-params: NOT tuned)"
fi
if [ -n "$pcl_args" ]; then
  read -r -a extra_pcl <<<"$pcl_args"
  pcl_flags+=("${extra_pcl[@]}")
  pcl_params="$pcl_params, with $pcl_args"
fi

# ---- the sequences ----------------------------------------------------------------------------
eval_sensors=("$heldout" "${in_dist[@]}")
seqs=()  # SENSOR SCENE SEQ MOUNT ROLE
for s in "${eval_sensors[@]}"; do
  role=$([ "$s" = "$heldout" ] && echo held-out || echo in-distribution)
  for e in "${catalogue[@]}"; do
    read -r cs scene seed mount <<<"$e"
    [ "$cs" = "$s" ] && seqs+=("$s $scene $seed $mount $role")
  done
done
synth_value() { sed -n "s/^$2 = //p" "$data/sequences/$1/synth.txt"; }
mkdir -p "$out/results" "$out/eval"
# commands.txt: every command that wrote something, appended by each invocation.
log_cmd() {
  local a line=""
  for a in "$@"; do
    if [[ $a =~ ^[A-Za-z0-9_./=:,+-]+$ ]]; then line+="$a "; else line+="$(printf '%q' "$a") "; fi
  done
  echo "${line% }" >>"$out/commands.txt"
}
echo "# $(date -u +%FT%TZ) scripts/sensor-generalisation.sh $invocation (in $caller)" >>"$out/commands.txt"
declare -A path_of height_of nframes_of
for entry in "${seqs[@]}"; do
  read -r s scene seq mount role <<<"$entry"
  dir=$data/sequences/$seq
  if [ ! -d "$dir/velodyne" ]; then
    if [ -e "$dir" ] || [ -e "$data/poses/$seq.txt" ]; then
      pwclo_die "$dir or $data/poses/$seq.txt exists but is not a finished sequence: remove both to regenerate it"
    fi
    echo "generating $s $scene (sequence $seq, seed $seq, mount $mount m, $frames frames) in $data"
    cmd=("$build/pwclo_synth" --out "$data" --sequence "$seq" --sensor "$s" --preset "$scene"
      --mount-height "$mount" --seed "$seq" --frames "$frames" --threads 1 --quiet)
    log_cmd "${cmd[@]}"
    "${cmd[@]}"
  fi
  if [ ! -f "$dir/synth.txt" ] || [ ! -f "$data/poses/$seq.txt" ]; then
    pwclo_die "$dir: no synth.txt or no $data/poses/$seq.txt: not a pwclo_synth sequence; remove it to regenerate"
  fi
  # The sequence must be the one the catalogue names: another one under this name would corrupt the table.
  for kv in "sensor=$s" "preset=$scene" "seed=$seq" "mount_pitch_deg=0"; do
    got=$(synth_value "$seq" "${kv%%=*}")
    [ "$got" = "${kv#*=}" ] ||
      pwclo_die "$dir/synth.txt: ${kv%%=*} = '$got', expected '${kv#*=}': not this script's sequence $seq; remove it or use another DATA_ROOT"
  done
  h=$(synth_value "$seq" sensor_height_m)
  awk -v a="$h" -v b="$mount" 'BEGIN { exit !(a + 0 == b + 0) }' ||
    pwclo_die "$dir/synth.txt: sensor_height_m = '$h', expected $mount; remove it or use another DATA_ROOT"
  n=$(find "$dir/velodyne" -name '*.bin' | wc -l)
  [ "$n" = "$(synth_value "$seq" frames)" ] || pwclo_die "$dir: $n scans but synth.txt says $(synth_value "$seq" frames) frames: an unfinished sequence? Remove it to regenerate"
  [ "$n" = "$frames" ] || echo "note: $dir has $n frames (not --frames $frames): it is used whole; remove it to regenerate"
  path_of[$seq]=$(synth_value "$seq" path_length_m) height_of[$seq]=$h nframes_of[$seq]=$n
done
# Seeds 901-912 must be nowhere else in DATA_ROOT (e.g. under another sequence name).
shopt -s nullglob
for f in "$data"/sequences/*/synth.txt; do
  seq=$(basename "$(dirname "$f")") seed=$(sed -n 's/^seed = //p' "$f")
  if [[ $seed =~ ^9(0[1-9]|1[0-2])$ ]] && [ "$seq" != "$seed" ]; then
    pwclo_die "$f: sequence $seq uses seed $seed, one of this script's held-out test seeds 901-912 (there must be no other use)"
  fi
done

# ---- segment lengths per scene ----------------------------------------------------------------
declare -A seqs_of
for entry in "${seqs[@]}"; do
  read -r _ scene seq _ _ <<<"$entry"
  seqs_of[$scene]="${seqs_of[$scene]:-}${seqs_of[$scene]:+,}$seq"
done
for scene in $scenes; do
  shortest=$(for seq in $(list "${seqs_of[$scene]}"); do echo "${path_of[$seq]}"; done | sort -g | head -1)
  if [ -z "${lengths_of[$scene]}" ]; then
    lengths_of[$scene]=$(awk -v p="$shortest" 'BEGIN {
      target = p / 8.5; u = 0
      for (e = -1; e <= 3; e++) for (k = 1; k <= 3; k++) {
        c = (k == 1 ? 1 : k == 2 ? 2 : 5) * 10 ^ e
        if (c <= target + 1e-9) u = c
      }
      if (u == 0) exit 1
      for (i = 1; i <= 8; i++) printf "%s%g", (i > 1 ? "," : ""), i * u
    }') || pwclo_die "$scene: the shortest ground-truth path is $shortest m, too short for segments of 0.1 m or more; generate longer sequences (--frames, after removing them)"
  fi
  echo "$scene: sequences ${seqs_of[$scene]}, shortest path $shortest m, segment lengths ${lengths_of[$scene]} m"
done

machine=$(pwclo_machine_report "$build")
echo "$machine"
echo

# ---- odometry ---------------------------------------------------------------------------------
rows=()  # NAME METHOD MODEL
for i in "${!model_names[@]}"; do rows+=("pwclo-${model_names[$i]} pwclo ${model_files[$i]}"); done
for m in "${pcl[@]}"; do rows+=("$m $m -"); done
total=$((${#rows[@]} * ${#seqs[@]})) k=0 start=$SECONDS
for row in "${rows[@]}"; do
  read -r name method weights <<<"$row"
  for entry in "${seqs[@]}"; do
    read -r s scene seq _ _ <<<"$entry"
    k=$((k + 1))
    dir=$out/results/$name
    if [ "$force" = 0 ] && [ -f "$dir/$seq.txt" ] && [ -f "$dir/${seq}_timings.csv" ]; then
      echo "[$k/$total] $name $s $scene ($seq): done before, kept ($dir; --force reruns)"
      continue
    fi
    cmd=("$build/pwclo_odometry" --method "$method" --dataset "$data" --sequence "$seq" --out "$dir"
      --guess identity --quiet)
    if [ "$method" = pwclo ]; then
      cmd+=(--model "$weights" --threads 1 --sensor-height "${height_of[$seq]}")
    else
      cmd+=("${pcl_flags[@]}")
    fi
    echo "[$k/$total] $name $s $scene ($seq) ($((SECONDS - start)) s so far)"
    log_cmd "${cmd[@]}"
    pwclo_timed_run "$out/runs.log" "$name" "$seq" "${cmd[@]}"
    ran=1
  done
done
if [ "${ran:-0}" = 1 ] || [ ! -f "$out/machine.txt" ]; then echo "$machine" >"$out/machine.txt"; fi

# ---- the metric, per scene ---------------------------------------------------------------------
dirs=()
for row in "${rows[@]}"; do dirs+=(--result-dir "$out/results/${row%% *}"); done
for scene in $scenes; do
  cmd=("$build/pwclo_eval" --gt-dir "$data" "${dirs[@]}" --sequences "${seqs_of[$scene]}"
    --lengths "${lengths_of[$scene]}" --out "$out/eval/$scene")
  [ -n "$step" ] && cmd+=(--step "$step")
  log_cmd "${cmd[@]}"
  "${cmd[@]}" >"$out/eval/$scene.log" 2>&1 || { cat "$out/eval/$scene.log" >&2; pwclo_die "pwclo_eval failed on the $scene sequences (log above)"; }
done

# ---- the table ---------------------------------------------------------------------------------
names=()
for row in "${rows[@]}"; do names+=("${row%% *}"); done
# One line per sequence: SENSOR SCENE SEQ ROLE MOUNT FRAMES PATH then t r per column.
table=$(
  for entry in "${seqs[@]}"; do
    read -r s scene seq mount role <<<"$entry"
    printf '%s %s %s %s %s %s %s' "$s" "$scene" "$seq" "$role" "$mount" "${nframes_of[$seq]}" "${path_of[$seq]}"
    for name in "${names[@]}"; do
      awk -F, -v m="$name" -v q="$seq" '$1 == m && $2 == q { t = $3; r = $4; f = 1 }
        END { printf " %s %s", (f && t != "" ? t : "nan"), (f && r != "" ? r : "nan") }' "$out/eval/$scene/metrics.csv"
    done
    echo
  done
)
# Summary lines: LABEL then mean t r per column, over the chosen rows; and the ratios.
summary=$(awk -v ncol=${#names[@]} -v held="$heldout" '
  function add(key, i, t, r) { if (t != "nan") { st[key, i] += t; nt[key, i]++ } if (r != "nan") { sr[key, i] += r; nr[key, i]++ } }
  function mean(s, n) { return n ? s / n : "nan" }
  function ratio(a, b) { return (a == "nan" || b == "nan" || b == 0) ? "nan" : a / b }
  {
    key = ($4 == "held-out" ? "H" : "I")
    for (i = 1; i <= ncol; i++) { add(key, i, $(6 + 2 * i), $(7 + 2 * i)); add(key $2, i, $(6 + 2 * i), $(7 + 2 * i)) }
  }
  END {
    split("H I Hurban Iurban Hparking Iparking", keys, " ")
    for (k in keys) for (i = 1; i <= ncol; i++) { mt[keys[k], i] = mean(st[keys[k], i], nt[keys[k], i]); mr[keys[k], i] = mean(sr[keys[k], i], nr[keys[k], i]) }
    n = split("mean_heldout:H mean_in_distribution:I ratio:H/I ratio_urban:Hurban/Iurban ratio_parking:Hparking/Iparking", lines, " ")
    for (j = 1; j <= n; j++) {
      split(lines[j], lk, ":"); printf "%s", lk[1]
      for (i = 1; i <= ncol; i++) {
        if (index(lk[2], "/")) { split(lk[2], ab, "/"); printf " %s %s", ratio(mt[ab[1], i], mt[ab[2], i]), ratio(mr[ab[1], i], mr[ab[2], i]) }
        else printf " %s %s", mt[lk[2], i], mr[lk[2], i]
      }
      print ""
    }
  }' <<<"$table")

fmt() { awk -v x="$1" -v d="${2:-2}" 'BEGIN { if (x == "nan" || x == "") print "n/a"; else printf "%.*f", d, x }'; }
heading() {
  case $1 in
    pwclo-*) echo "PWCLO-Net ${1#pwclo-}" ;;
    icp) echo "PCL ICP" ;; icp_plane) echo "PCL ICP point-to-plane" ;; gicp) echo "PCL GICP" ;; ndt) echo "PCL NDT" ;;
  esac
}
md=$out/generalisation.md csv=$out/generalisation.csv scsv=$out/summary.csv
{
  echo "Held-out sensor: **$heldout** (the first model, ${model_names[0]}, is the one trained without it); in-distribution: ${in_dist[*]}."
  models_text=$(for i in "${!model_names[@]}"; do printf '%s = %s; ' "${model_names[$i]}" "${model_files[$i]}"; done)
  echo "Models: ${models_text%; }."
  echo "t_rel % / r_rel deg/100 m (pwclo_eval, double precision, start every ${step:-10} frames), guess identity;"
  echo "segments: urban ${lengths_of[urban]} m, parking ${lengths_of[parking]} m (NOT KITTI's 100..800 m)."
  echo "PWCLO-Net: 1 libtorch thread, --sensor-height = the mount. PCL parameters: $pcl_params."
  echo
  printf '| sensor | scene | seq | mount m | frames | path m |'
  for name in "${names[@]}"; do printf ' %s |' "$(heading "$name")"; done
  printf '\n|---|---|---|---|---|---|'
  for _ in "${names[@]}"; do printf -- '---|'; done
  echo
  while read -r s scene seq role mount nf path rest; do
    read -r -a v <<<"$rest"
    label=$s
    [ "$role" = held-out ] && label="**$s** (held out)"
    printf '| %s | %s | %s | %s | %s | %s |' "$label" "$scene" "$seq" "$mount" "$nf" "$(fmt "$path" 1)"
    for ((i = 0; i < ${#names[@]}; i++)); do printf ' %s / %s |' "$(fmt "${v[$((2 * i))]}")" "$(fmt "${v[$((2 * i + 1))]}")"; done
    echo
  done <<<"$table"
  while read -r label rest; do
    read -r -a v <<<"$rest"
    case $label in
      mean_heldout) text="mean on $heldout (held out)" d=2 ;;
      mean_in_distribution) text="mean on ${in_dist[*]}" d=2 ;;
      ratio) text="ratio held-out / in-distribution" d=2 ;;
      ratio_urban) text="ratio, urban only" d=2 ;;
      ratio_parking) text="ratio, parking only" d=2 ;;
    esac
    printf '| %s | | | | | |' "$text"
    for ((i = 0; i < ${#names[@]}; i++)); do
      a=$(fmt "${v[$((2 * i))]}" "$d") b=$(fmt "${v[$((2 * i + 1))]}" "$d")
      [[ $label == ratio* ]] && a="${a}x" b="${b}x"
      printf ' %s / %s |' "$a" "$b"
    done
    echo
  done <<<"$summary"
  echo
  # The done-when on the overall means (the goal as stated), and per scene (the overall mean is
  # dominated by the scene with the larger errors, so a scene can fail under an overall pass).
  verdicts=$(awk -v m="$max_ratio" '$1 ~ /^ratio/ {
      t = $2; r = $3; ok = (t != "nan" && r != "nan" && t <= m && r <= m)
      printf "%s %s %.2f %.2f\n", $1, (t == "nan" || r == "nan" ? "undecided" : ok ? "met" : "not-met"), (t == "nan" ? -1 : t), (r == "nan" ? -1 : r)
    }' <<<"$summary")
  read -r _ overall t_ratio r_ratio <<<"$(grep '^ratio ' <<<"$verdicts")"
  scene_text="" scene_fail=0
  while read -r label v t r; do
    [ "$label" = ratio ] && continue
    scene_text+="${scene_text:+; }${label#ratio_} t_rel ${t}x, r_rel ${r}x ($v)"
    [ "$v" = met ] || scene_fail=1
  done <<<"$verdicts"
  case $overall in
    met) [ "$scene_fail" = 0 ] && verdict="MET (overall and in each scene)" || verdict="MET on the overall means, NOT in every scene" ;;
    not-met) verdict="NOT met" ;;
    *) verdict="cannot be decided (a mean is missing)" ;;
  esac
  echo "Goal: ${model_names[0]}'s t_rel and r_rel on $heldout within ${max_ratio}x of its means on" \
    "the in-distribution sensors: overall t_rel ${t_ratio}x, r_rel ${r_ratio}x; per scene: $scene_text. **$verdict**."
} >"$md"
{
  printf 'sensor,scene,sequence,role,mount_height_m,frames,path_length_m,segment_lengths_m'
  for name in "${names[@]}"; do printf ',%s_t_rel_pct,%s_r_rel_deg_per_100m' "$name" "$name"; done
  echo
  while read -r s scene seq role mount nf path rest; do
    printf '%s,%s,%s,%s,%s,%s,%s,%s' "$s" "$scene" "$seq" "$role" "$mount" "$nf" "$path" "${lengths_of[$scene]//,/;}"
    for x in $rest; do printf ',%s' "$([ "$x" = nan ] || echo "$x")"; done
    echo
  done <<<"$table"
} >"$csv"
{
  printf 'row,heldout,in_distribution'
  for name in "${names[@]}"; do printf ',%s_t_rel,%s_r_rel' "$name" "$name"; done
  echo
  while read -r label rest; do
    printf '%s,%s,%s' "$label" "$heldout" "${in_dist[*]}"
    for x in $rest; do printf ',%s' "$([ "$x" = nan ] || echo "$x")"; done
    echo
  done <<<"$summary"
} >"$scsv"

echo
echo "== Generalisation: held-out sensor $heldout"
echo
cat "$md"
echo
echo "written: $md, $csv, $scsv; pwclo_eval's tables (with the time per pair) and plots: $out/eval/{urban,parking}/"
echo "done in $((SECONDS - start)) s"
