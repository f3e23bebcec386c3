#!/usr/bin/env bash
# Submits a sweep to SLURM after printing what it will submit: per options file its archive, its
# tasks and their estimated core-hours and expected wall time (from sphero-sweep -dry_run), then
# the sbatch commands. One options file: one job (jobs/sweep.sbatch). Several: one job array, an
# element (shard, archive) per file (jobs/sweep_array.sbatch), and a merge job that waits for the
# array (jobs/merge.sbatch).
#
#   jobs/submit.sh [-n] [-r RANKS] [-t TIME] [-m MERGED.h5] OPTIONS_FILE ... [-- OPTIONS]
#
#   -n, --dry          print only, submit nothing
#   -r, --ranks R      MPI ranks per job (sbatch --ntasks; default SPHERO_RANKS or 2); rank 0 only
#                      schedules, so R ranks run R - 1 tasks at a time
#   -t, --time T       time limit of each run (sbatch --time; default the scripts' 24:00:00); the
#                      jobs continue across limits, a longer limit only means fewer restarts
#   -m, --merge OUT    the merged archive of several shards (default merged.h5)
#   -a, --at-once M    run at most M array elements at a time (--array=0-K%M)
#   -s, --sbatch ARGS  more sbatch options for every job, one word-split string ("-p long -A x");
#                      sbatch's own variables (SBATCH_PARTITION, SBATCH_ACCOUNT, ...) work too
#   --speed-ns NS      speed for the estimates, ns per particle-step (default: measured here once)
#   OPTIONS            sphero-sweep options after `--`, for every shard
#
# Paths: the programs default to build/bin/ of this checkout (SPHERO_SWEEP, SPHERO_ARCHIVE_TOOL
# override), and relative paths in options files are taken from the current folder, which is the
# jobs' working folder. SPHERO_RESUBMIT=chain (one options file only) makes the job continue by
# successor jobs instead of requeueing; see jobs/sweep.sbatch for every setting.
set -euo pipefail

jobs_dir=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$jobs_dir")

dry=0 ranks=${SPHERO_RANKS:-2} time_limit='' merged=merged.h5 at_once='' sbatch_extra='' speed_ns=''
files=() sweep_opts=()
usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2; exit "${1:-1}"; }
need() { [ $# -ge 2 ] || { echo "submit.sh: $1 needs a value" >&2; exit 1; }; }
while [ $# -gt 0 ]; do
  case $1 in
    -n | --dry) dry=1 ;;
    -r | --ranks) need "$@"; ranks=$2; shift ;;
    -t | --time) need "$@"; time_limit=$2; shift ;;
    -m | --merge) need "$@"; merged=$2; shift ;;
    -a | --at-once) need "$@"; at_once=$2; shift ;;
    -s | --sbatch) need "$@"; sbatch_extra=$2; shift ;;
    --speed-ns) need "$@"; speed_ns=$2; shift ;;
    -h | --help) usage 0 ;;
    --) shift; sweep_opts=("$@"); break ;;
    -*) echo "submit.sh: unknown option $1" >&2; usage ;;
    *) files+=("$1") ;;
  esac
  shift
done
[ ${#files[@]} -gt 0 ] || { echo "submit.sh: no options file given" >&2; usage; }
case $ranks in '' | *[!0-9]* | 0 | 1) echo "submit.sh: --ranks must be 2 or more (rank 0 only schedules)" >&2; exit 1 ;; esac

export SPHERO_SWEEP=${SPHERO_SWEEP:-$root/build/bin/sphero-sweep}
export SPHERO_ARCHIVE_TOOL=${SPHERO_ARCHIVE_TOOL:-$(dirname "$SPHERO_SWEEP")/sphero-archive}
export SPHERO_JOBS_DIR=$jobs_dir
export SPHERO_RANKS=$ranks
for p in "$SPHERO_SWEEP" "$SPHERO_ARCHIVE_TOOL"; do
  [ -x "$p" ] || { echo "submit.sh: no program at $p (build first, or set SPHERO_SWEEP)" >&2; exit 1; }
done
resubmit=${SPHERO_RESUBMIT:-requeue}
if [ "$resubmit" = chain ] && [ ${#files[@]} -gt 1 ]; then
  echo "submit.sh: SPHERO_RESUBMIT=chain works for one options file only: array elements continue by requeue" >&2
  exit 1
fi

# ---- what each options file holds -----------------------------------------------------------

abs_files=() archives=()
total_tasks=0 total_hours=0
for f in "${files[@]}"; do
  [ -r "$f" ] || { echo "submit.sh: cannot read options file $f" >&2; exit 1; }
  a=$(cd "$(dirname "$f")" && pwd)/$(basename "$f")
  abs_files+=("$a")
  archives+=("$(bash "$jobs_dir/sweep.sbatch" --paths "$a" "${sweep_opts[@]}" | sed -n 1p)")
  speed=()
  [ -z "$speed_ns" ] || speed=(-speed_ns "$speed_ns")
  if ! table=$(OMPI_MCA_ess_singleton_isolated=1 "$SPHERO_SWEEP" -options_file "$a" \
    "${sweep_opts[@]}" -dry_run -ranks "$ranks" "${speed[@]}" 2>&1); then
    printf '%s\n' "$table" | tail -n 5 >&2
    echo "submit.sh: sphero-sweep -dry_run refused $f (its message is above); nothing submitted" >&2
    exit 1
  fi
  # "sweep: T tasks; cost at S ns per particle-step (...)", "totals: T tasks, P particle-steps,
  # H core-hours; longest task ...", "expected wall time: W h on K workers".
  if [ -z "$speed_ns" ]; then
    speed_ns=$(printf '%s\n' "$table" | sed -n 's/^sweep: .* cost at \([0-9.e+-]*\) ns per particle-step.*/\1/p')
    [ -z "$speed_ns" ] || echo "estimates at $speed_ns ns per particle-step, measured here by sphero-sweep -dry_run (--speed-ns sets another)"
  fi
  tasks=$(printf '%s\n' "$table" | sed -n 's/^totals: \([0-9]*\) tasks.*/\1/p')
  hours=$(printf '%s\n' "$table" | sed -n 's/^totals: .* \([0-9.e+-]*\) core-hours.*/\1/p')
  longest=$(printf '%s\n' "$table" | sed -n 's/^totals: .*; longest task \([0-9.e+-]* h\).*/\1/p')
  wall=$(printf '%s\n' "$table" | sed -n 's/^expected wall time: \([0-9.e+-]* h\).*/\1/p')
  printf '%3d  %s -> %s: %s tasks, %s core-hours, longest task %s, wall about %s\n' \
    $((${#archives[@]} - 1)) "$f" "${archives[-1]}" "$tasks" "$hours" "$longest" "$wall"
  total_tasks=$((total_tasks + ${tasks:-0}))
  total_hours=$(awk -v a="$total_hours" -v b="${hours:-0}" 'BEGIN { print a + b }')
done
dups=$(printf '%s\n' "${archives[@]}" | sort | uniq -d)
if [ -n "$dups" ]; then
  echo "submit.sh: several options files write the same archive: $dups (give each its own -output)" >&2
  exit 1
fi
at_a_time="$((ranks - 1)) tasks at a time"
[ "$ranks" -gt 2 ] || at_a_time="1 task at a time"
echo "total: $total_tasks tasks, $total_hours core-hours; $ranks ranks per job ($at_a_time)"

# ---- the sbatch commands --------------------------------------------------------------------

read -ra extra <<<"$sbatch_extra"
common=(--ntasks="$ranks")
[ -z "$time_limit" ] || common+=(--time="$time_limit")
common+=("${extra[@]}")

show() { printf '  %q' "$1"; shift; printf ' %q' "$@"; printf '\n'; }
submit() { # prints the job id (or a placeholder when dry)
  if [ "$dry" -eq 1 ]; then
    echo "$1"
  else
    shift
    sbatch --parsable "$@" | cut -d';' -f1
  fi
}

if [ ${#files[@]} -eq 1 ]; then
  cmd=("${common[@]}")
  if [ "$resubmit" = chain ]; then
    # The successors get the same options; --no-requeue, or a requeue after a lost node would
    # submit a second successor.
    cmd+=(--no-requeue)
    SPHERO_SBATCH_ARGS="${cmd[*]}"
    export SPHERO_SBATCH_ARGS
  fi
  cmd+=("$jobs_dir/sweep.sbatch" "${abs_files[0]}" "${sweep_opts[@]}")
  echo "sbatch (SPHERO_RESUBMIT=$resubmit):"
  show sbatch "${cmd[@]}"
  id=$(submit JOB "${cmd[@]}")
  [ "$dry" -eq 1 ] && { echo "dry run: nothing submitted"; exit 0; }
  echo "submitted job $id; its log: slurm-$id.out; the archive: ${archives[0]}"
  exit 0
fi

last=$((${#files[@]} - 1))
range="0-$last${at_once:+%$at_once}"
array_cmd=(--array="$range" "${common[@]}" "$jobs_dir/sweep_array.sbatch" "${abs_files[@]}")
[ ${#sweep_opts[@]} -eq 0 ] || array_cmd+=(-- "${sweep_opts[@]}")
echo "job array, one element per options file (element i: file i above):"
show sbatch "${array_cmd[@]}"
array=$(submit ARRAY "${array_cmd[@]}")
merge_cmd=(--dependency="afterany:$array" --kill-on-invalid-dep=yes "${extra[@]}"
  "$jobs_dir/merge.sbatch" "$merged" "${archives[@]}")
echo "merge of the ${#files[@]} archives into $merged, after every element has ended:"
show sbatch "${merge_cmd[@]}"
merge=$(submit MERGE "${merge_cmd[@]}")
[ "$dry" -eq 1 ] && { echo "dry run: nothing submitted"; exit 0; }
echo "submitted array $array (logs slurm-${array}_<i>.out) and merge job $merge (log slurm-$merge.out)"
