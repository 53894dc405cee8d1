# shellcheck shell=bash
# Shared by the scripts that generate data, run the comparison and report it (sourced, not run):
# scripts/benchmark.sh, scripts/main-job.sh, scripts/model-card-eval.sh and
# scripts/make-synthetic-dataset.sh. The caller has cd'd to the repository root.

# Prints a script's header comment, the lines after "#!" up to its first line of code, without
# their "# ": the --help of the scripts that keep their usage there. Usage: pwclo_print_header "$0"
pwclo_print_header() {
  awk 'NR > 1 && !/^#/ { exit } NR > 1 { print substr($0, 3) }' "$1"
}

# Prints "SCRIPT: error: MESSAGE" on stderr and exits with status 2 (a usage or input error).
pwclo_die() {
  echo "$(basename "$0"): error: $*" >&2
  exit 2
}

# pwclo_synth arguments of the held-out synthetic test sequences 07-10 (docs/model-card.md; their
# seeds are never used in training). Fails for any other sequence.
pwclo_test_sequence_args() {
  local gt=data/kitti_gt_poses
  case $1 in
    07) echo "--preset urban --seed 201" ;;
    08) echo "--preset country --seed 202" ;;
    09) echo "--preset urban --trajectory $gt/09.txt --seed 203" ;;
    10) echo "--preset highway --seed 204" ;;
    *) return 1 ;;
  esac
}

# pwclo_require_tools BUILD_DIR TOOL...: every TOOL (a path under BUILD_DIR) is an executable, or
# the script stops saying how to build it.
pwclo_require_tools() {
  local build=$1 tool
  shift
  for tool in "$@"; do
    [ -x "$build/$tool" ] && continue
    local target=${tool##*/} extra=""
    [ "${tool%%/*}" = benchmarks ] && extra=" -DPWCLO_BUILD_BENCHMARKS=ON"
    pwclo_die "$build/$tool: not built. Build it: cmake -S . -B $build -G Ninja -DCMAKE_BUILD_TYPE=Release$extra && cmake --build $build --target $target (or set PWCLO_BUILD_DIR to the build folder that has it)"
  done
}

# The machine and the versions behind a set of timings, as "key: value" lines.
# The odometry methods, comma-separated, as pwclo_odometry --list-methods names them (the one
# place they are listed: pcl_pwclo::baselineNames() and "pwclo"). Usage: pwclo_method_names BUILD [pcl]
# ("pcl": PCL's methods only).
pwclo_method_names() {
  local names
  names=$("$1/pwclo_odometry" --list-methods) || pwclo_die "$1/pwclo_odometry --list-methods failed: rebuild the tools"
  [ "${2:-}" = pcl ] && names=$(grep -vx pwclo <<<"$names")
  paste -sd, <<<"$names"
}

# Dies unless every name of the comma-separated LIST is one of KNOWN (comma-separated, from
# pwclo_method_names). Usage: pwclo_check_methods OPTION LIST KNOWN [HINT]  (HINT ends the message)
pwclo_check_methods() {
  local m
  for m in ${2//,/ }; do
    [[ ",$3," == *",$m,"* ]] || pwclo_die "$1: unknown method '$m'; choose from $3${4:+ $4}"
  done
}

pwclo_machine_report() {
  local build=$1 cache="$1/CMakeCache.txt" type="?" flags=""
  if [ -f "$cache" ]; then
    type=$(sed -n 's/^CMAKE_BUILD_TYPE:STRING=//p' "$cache")
    flags=$(sed -n "s/^CMAKE_CXX_FLAGS_${type^^}:STRING=//p" "$cache")
  fi
  local pkg
  echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "cpu: $(LC_ALL=C lscpu | sed -n 's/^Model name: *//p' | head -1)"
  echo "cores: $(nproc) (lscpu: $(LC_ALL=C lscpu | sed -n 's/^CPU(s): *//p' | head -1) CPUs, $(LC_ALL=C lscpu | sed -n 's/^Thread(s) per core: *//p') thread(s) per core)"
  echo "memory: $(awk '/^MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo)"
  echo "os: $(. /etc/os-release && echo "$PRETTY_NAME"), kernel $(uname -r)"
  echo "compiler: $(g++ --version | head -1)"
  echo "build: $build, CMAKE_BUILD_TYPE=$type, CXX flags: ${flags:-none}"
  for pkg in libpcl-dev libtorch-dev libopenblas0-openmp libbenchmark-dev; do
    echo "$pkg: $(dpkg-query -W -f='${Version}' "$pkg" 2>/dev/null || echo 'not installed')"
  done
  echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet HEAD 2>/dev/null || echo ' (with uncommitted changes)')"
  echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
}

# pwclo_timed_run RUNS_LOG NAME SEQUENCE CMD...: runs CMD and appends a line to RUNS_LOG with its
# wall time and the load average before and after (the record behind a table's timings).
pwclo_timed_run() {
  local log=$1 name=$2 seq=$3 load0 t0
  shift 3
  load0=$(cut -d' ' -f1 /proc/loadavg) t0=$SECONDS
  "$@"
  echo "$(date -u +%FT%TZ) $name $seq wall_s=$((SECONDS - t0)) load_before=$load0 load_after=$(cut -d' ' -f1 /proc/loadavg)" >>"$log"
}
