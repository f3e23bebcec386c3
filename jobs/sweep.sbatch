#!/usr/bin/env bash
# A whole sphero-sweep as a SLURM job that runs until the sweep is done, across time limits.
#
#   sbatch -n 16 jobs/sweep.sbatch OPTIONS_FILE [sphero-sweep options ...]
#   sbatch -n 16 jobs/sweep.sbatch -alpha 0,1 -phi 0.84:0.86:0.01 -gdot 1e-4 -output s.h5
#
# SLURM sends USR1 to this shell some minutes before the time limit (--signal=B:USR1@300); it is
# passed on to the launcher (mpirun or srun), which passes it to the ranks; the sweep checkpoints
# every running task and exits 75, and the job continues in a new run: by requeueing itself (the
# default) or through a successor job submitted when it started. Every run continues the archive
# bit for bit. The job stops continuing, and says why in its log, when the sweep is complete (0),
# when some tasks failed (3), on bad options or files (1: e.g. an archive of another build or of
# other model options), when a write failed (74: a full disk), when it was cancelled (SIGTERM), or
# after SPHERO_MAX_STALLS runs in a row that crashed or changed no task file.
#
# Log lines of this script start with "sphero-job:"; the last one of a run says what happens next:
# "sphero-job: done", "sphero-job: stopping", "sphero-job: requeueing" or "sphero-job: successor".
# Each run also appends one line to <archive>.joblog (the history, and the count of stalled runs).
#
# Settings (environment; sbatch passes the submitting shell's environment to the job):
#   SPHERO_SWEEP        sphero-sweep (default build/bin/sphero-sweep in the job's working folder)
#   SPHERO_ARCHIVE_TOOL sphero-archive (default: beside SPHERO_SWEEP)
#   SPHERO_LAUNCHER     mpirun (default) or srun (srun --mpi=pmix, where SLURM has PMIx)
#   SPHERO_MPIRUN       the mpirun command (default mpirun); SPHERO_MPIRUN_ARGS extra words for it
#                       (e.g. --oversubscribe, to run more ranks than the job's tasks)
#   SPHERO_SRUN_ARGS    extra words for srun (default --mpi=pmix)
#   SPHERO_RANKS        MPI ranks (default SLURM_NTASKS). Rank 0 only schedules (a few per cent
#                       of a core), so SLURM_NTASKS + 1 ranks with --oversubscribe keeps every core
#                       busy with tasks.
#   SPHERO_RESUBMIT     requeue (default): `scontrol requeue` this job (same job id, same sbatch
#                       options, the log appended, array elements stay in their array);
#                       chain: at the start, submit a successor that runs only if this job ends
#                       badly (--dependency=afternotok), so it also continues after a hard kill
#                       at the limit or a lost node; the successor gets SPHERO_SBATCH_ARGS;
#                       none: never continue by itself.
#   SPHERO_SBATCH_ARGS  sbatch options of a chain successor (e.g. "-n 16 --time=24:00:00 -p long");
#                       the #SBATCH lines below apply to it as to the first job
#   SPHERO_MAX_STALLS   runs in a row that crashed (an exit other than 0, 1, 3, 74, 75) or changed
#                       no task file before the job stops continuing (default 3)
#   SPHERO_MAX_RUNS     most runs of one job or chain (default 0: no limit)
#
# `bash jobs/sweep.sbatch --paths OPTIONS...` prints the archive and the task folder that
# sphero-sweep would use with OPTIONS (one per line) and exits; jobs/submit.sh uses it.
#SBATCH --job-name=sphero-sweep
#SBATCH --ntasks=2
#SBATCH --time=24:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --requeue
#SBATCH --open-mode=append
# Not -e: every exit status of the sweep is looked at below.
set -uo pipefail

# ---- the archive and task folder that the options name ----------------------------------------

# The words of the options, with each `-options_file F` replaced by F's words (a '#' starts a
# comment there), in order: PETSc reads them that way, and a later value of an option wins.
option_words() {
  local depth=$1
  shift
  while [ $# -gt 0 ]; do
    if [ "$1" = -options_file ] && [ $# -ge 2 ]; then
      if [ "$depth" -gt 8 ] || [ ! -r "$2" ]; then
        printf '%s\n' "$1" "$2"
      else
        # Word splitting is the point here; globbing is not.
        set -f
        # shellcheck disable=SC2046
        option_words $((depth + 1)) $(sed 's/#.*//' "$2")
        set +f
      fi
      shift 2
    else
      printf '%s\n' "$1"
      shift
    fi
  done
}

# Sets `archive` and `task_dir` from the options given (sphero-sweep's defaults otherwise).
find_paths() {
  local words=() k
  mapfile -t words < <(option_words 0 "$@")
  if [ "${#words[@]}" -eq 0 ]; then
    archive=default_sweep.h5  # no option at all: sphero-sweep's built-in default sweep
  else
    archive=sphero_sweep.h5
  fi
  task_dir=
  for ((k = 0; k + 1 < ${#words[@]}; ++k)); do
    case ${words[k]} in
      -output) archive=${words[k + 1]} ;;
      -task_dir) task_dir=${words[k + 1]} ;;
    esac
  done
  [ -n "$task_dir" ] || task_dir=$archive.tasks
}

# A first argument that is not an option is an options file.
sweep_args() {
  if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
    printf '%s\n' -options_file "$1"
    shift
  fi
  [ $# -eq 0 ] || printf '%s\n' "$@"
}

if [ "${1:-}" = --paths ]; then
  shift
  mapfile -t args < <(sweep_args "$@")
  find_paths "${args[@]}"
  printf '%s\n' "$archive" "$task_dir"
  exit 0
fi

# ---- settings --------------------------------------------------------------------------------

mapfile -t args < <(sweep_args "$@")
find_paths "${args[@]}"
sweep=${SPHERO_SWEEP:-build/bin/sphero-sweep}
archive_tool=${SPHERO_ARCHIVE_TOOL:-$(dirname "$sweep")/sphero-archive}
launcher=${SPHERO_LAUNCHER:-mpirun}
ranks=${SPHERO_RANKS:-${SLURM_NTASKS:-2}}
resubmit=${SPHERO_RESUBMIT:-requeue}
max_stalls=${SPHERO_MAX_STALLS:-3}
max_runs=${SPHERO_MAX_RUNS:-0}
job=${SLURM_JOB_ID:-}
# An array element is named as SLURM names it (123_4); its own job id is what scontrol takes.
job_name=${job:-"(not under SLURM)"}
if [ -n "${SLURM_ARRAY_JOB_ID:-}" ] && [ -n "${SLURM_ARRAY_TASK_ID:-}" ]; then
  job_name="${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} (job $job)"
fi
# Runs of this job so far: requeues count in SLURM_RESTART_COUNT, chain links in SPHERO_CHAIN_RUN.
run=$((${SPHERO_CHAIN_RUN:-0} + ${SLURM_RESTART_COUNT:-0}))
joblog=$archive.joblog
started=$(date +%s)

say() { printf 'sphero-job: %s %s\n' "$(date '+%Y-%m-%d %H:%M:%S')" "$*"; }

say "job $job_name run $run on $(hostname): sphero-sweep on $ranks ranks ($launcher), archive $archive, task files in $task_dir"
say "command: $sweep ${args[*]}"

case $launcher in mpirun | srun) ;; *)
  say "stopping: SPHERO_LAUNCHER is '$launcher'; use mpirun or srun"
  exit 1
  ;;
esac
case $resubmit in requeue | chain | none) ;; *)
  say "stopping: SPHERO_RESUBMIT is '$resubmit'; use requeue, chain or none"
  exit 1
  ;;
esac
if [ "$resubmit" = chain ] && [ -n "${SLURM_ARRAY_JOB_ID:-}" ]; then
  # A successor would stand outside the array, and a job waiting on the array (the merge) would
  # start before the shard is done.
  say "stopping: SPHERO_RESUBMIT=chain does not work for array elements; use requeue"
  exit 1
fi
if [ ! -x "$sweep" ]; then
  say "stopping: no program at SPHERO_SWEEP=$sweep (working folder $(pwd))"
  exit 1
fi

# Runs that stalled in a row before this one: the last line of the joblog, if this run continues
# a job (a new submission starts counting afresh).
stalls=0
if [ "$run" -gt 0 ] && [ -r "$joblog" ]; then
  last=$(tail -n 1 "$joblog")
  case $last in *" stalls="*)
    stalls=${last##* stalls=}
    stalls=${stalls%% *}
    ;;
  esac
  case $stalls in '' | *[!0-9]*) stalls=0 ;; esac
fi
if [ "$max_runs" -gt 0 ] && [ "$run" -ge "$max_runs" ]; then
  say "stopping: this is run $run and SPHERO_MAX_RUNS is $max_runs; submit again to go on"
  exit 1
fi

# ---- a chain successor, submitted before the work so that a hard kill still leaves it ---------

successor=
if [ "$resubmit" = chain ] && [ -n "$job" ]; then
  read -ra sbatch_args <<<"${SPHERO_SBATCH_ARGS:-}"
  # $0 is SLURM's copy of this script, read by sbatch now; SLURM_RESTART_COUNT would leak into
  # the successor's environment and be taken for its own.
  if successor=$(env -u SLURM_RESTART_COUNT SPHERO_CHAIN_RUN=$((run + 1)) \
    sbatch --parsable --dependency="afternotok:$job" --kill-on-invalid-dep=yes \
    "${sbatch_args[@]}" "$0" "$@" 2>&1); then
    successor=${successor%%;*}
    say "successor job $successor submitted; it runs only if this run stops before the sweep is done"
  else
    say "warning: could not submit a successor ($successor); this run will not continue by itself"
    successor=
  fi
fi
cancel_successor() {
  if [ -n "$successor" ]; then
    scancel "$successor" 2>/dev/null && say "successor job $successor cancelled"
  fi
}

# ---- the run ---------------------------------------------------------------------------------

# Open MPI jobs started at the same moment on one node may race for one session folder.
ompi_tmp="${TMPDIR:-/tmp}/sphero-ompi-${job:-$$}"
export OMPI_MCA_orte_tmpdir_base="$ompi_tmp"
mkdir -p "$ompi_tmp"
marker=$(mktemp "${TMPDIR:-/tmp}/sphero-run-start.XXXXXX")
trap 'rm -rf "$ompi_tmp" "$marker"' EXIT

if [ "$launcher" = srun ]; then
  read -ra launch <<<"${SPHERO_SRUN_ARGS:---mpi=pmix}"
  launch=(srun -n "$ranks" "${launch[@]}")
else
  read -ra launch <<<"${SPHERO_MPIRUN_ARGS:-}"
  launch=("${SPHERO_MPIRUN:-mpirun}" -np "$ranks" "${launch[@]}")
fi

"${launch[@]}" "$sweep" "${args[@]}" &
child=$!
# USR1 (the time limit is near) and TERM (scancel, or the limit itself) both reach the ranks as
# USR1: a SIGTERM sent to mpirun itself makes it exit 1 although the ranks stopped cleanly with 75.
# The shell has to sit in `wait` (not in a foreground command) for a trap to run at once.
signalled=
# shellcheck disable=SC2317 # called from the traps
on_signal() {
  signalled=$1
  say "$1 received: passed to the sweep as USR1; every running task writes its checkpoint"
  kill -USR1 "$child" 2>/dev/null
}
trap 'on_signal USR1' USR1
trap 'on_signal TERM' TERM
while :; do
  wait "$child"
  code=$?
  kill -0 "$child" 2>/dev/null || break # wait returned for a trapped signal: wait again
done
# A signal from here on finds the sweep ended: noted, so that it cannot kill this shell (the
# default for USR1) before the outcome is logged and the job requeued. SLURM may send the
# limit's USR1 up to 60 s earlier than asked (sbatch --signal), so it can come just after a
# sweep that finished in time.
# shellcheck disable=SC2317 # called from the traps
late_signal() {
  say "$1 received after the sweep ended: nothing to pass on"
  if [ "$1" = TERM ]; then signalled=${signalled:-TERM}; fi
}
trap 'late_signal USR1' USR1
trap 'late_signal TERM' TERM

elapsed=$(($(date +%s) - started))
took=$(printf '%dh%02dm%02ds' $((elapsed / 3600)) $((elapsed % 3600 / 60)) $((elapsed % 60)))
progress=no
if [ -d "$task_dir" ] && [ -n "$(find "$task_dir" -type f -newer "$marker" -print -quit)" ]; then
  progress=yes
fi
# What the exit status says. A 1 after a signal is not taken for bad input: mpirun exits 1 when
# it gets a SIGTERM itself (scancel signals every process of the job), however cleanly the ranks
# stopped, and a signal that comes while the ranks start, before they handle it, ends them with
# an odd status; the next run says 1 again if the input really is bad.
case $code in
  0) outcome=complete meaning="every task finished" ;;
  3) outcome=failed meaning="done, but some tasks failed" ;;
  74) outcome=write-failed meaning="a write failed" ;;
  75) outcome=stopped meaning="stopped, every running task checkpointed" ;;
  1) outcome=bad-input meaning="bad options or files, nothing run" ;;
  70) outcome=crashed meaning="aborted (MPI_Abort)" ;;
  *) outcome=crashed meaning="crashed or killed$([ "$code" -gt 128 ] && echo " (signal $((code - 128)))")" ;;
esac
if [ "$outcome" = bad-input ] && [ -n "$signalled" ]; then
  outcome=crashed meaning="1 after $signalled: mpirun's own status when it is signalled too, or the ranks were not ready for the signal yet"
fi
if [ "$outcome" = stopped ] && [ "$progress" = yes ]; then
  stalls=0
elif [ "$outcome" = stopped ] || [ "$outcome" = crashed ]; then
  stalls=$((stalls + 1))
fi
say "sphero-sweep ended with $code ($meaning) after $took; task files changed: $progress"

# Which tasks failed, from the archive (rows whose status is "failed").
failed_tasks() {
  "$archive_tool" show "$archive" 2>/dev/null | awk '$2 == "failed" { print $1 }'
}

action=
case $outcome in
  complete)
    action=complete
    summary=$("$archive_tool" show "$archive" 2>/dev/null | tail -n 1)
    summary=${summary%%;*}
    say "done: the sweep is complete ($summary); archive $archive"
    ;;
  failed)
    action=stop:failed
    mapfile -t failed < <(failed_tasks)
    say "stopping: ${#failed[@]} task(s) failed: ${failed[*]:0:20}$([ ${#failed[@]} -gt 20 ] && echo " ...")"
    say "stopping: see '$archive_tool show $archive' (messages in /tasks/message); after a fix, submit again with -retry_failed to run them again"
    ;;
  bad-input)
    action=stop:bad-input
    say "stopping: sphero-sweep refused the options or files (its message is above: e.g. an archive of another build, which -accept_other_build allows, or of other model options); nothing was run"
    ;;
  write-failed)
    action=stop:write-failed
    say "stopping: a write failed (a full disk or quota?); nothing is lost: free space, then submit the same command again"
    ;;
  *)
    if [ "$signalled" = TERM ]; then
      action=stop:cancelled
      say "stopping: cancelled or killed at the limit (SIGTERM); the sweep checkpointed if it had the time; submit the same command again to continue"
    elif [ "$stalls" -ge "$max_stalls" ]; then
      action=stop:stalled
      say "stopping: $stalls runs in a row crashed or changed no task file (SPHERO_MAX_STALLS=$max_stalls); see the messages above and $joblog"
    elif [ -z "$job" ]; then
      action=stop:not-slurm
      say "stopping: not under SLURM; run the same command again to continue"
    elif [ "$resubmit" = none ]; then
      action=stop:no-resubmit
      say "stopping: SPHERO_RESUBMIT=none; submit the same command again to continue"
    fi
    ;;
esac

if [ -z "$action" ]; then
  why="the sweep stopped before its end"
  [ "$outcome" = stopped ] || why="the sweep ended with $code (stalled runs in a row: $stalls of $max_stalls)"
  if [ "$resubmit" = requeue ]; then
    action=requeue
  else
    action=successor:$successor
  fi
fi
[ -n "$job" ] && printf '%s job=%s run=%d exit=%d progress=%s action=%s stalls=%d\n' \
  "$(date '+%Y-%m-%dT%H:%M:%S')" "$job" "$run" "$code" "$progress" "$action" "$stalls" >>"$joblog"

case $action in
  requeue)
    say "requeueing job $job_name ($why): run $((run + 1)) continues from the checkpoints"
    rm -rf "$ompi_tmp" "$marker" # scontrol requeue ends this shell at once
    if ! out=$(scontrol requeue "$job" 2>&1); then
      say "stopping: scontrol requeue failed ($out); submit the same command again to continue"
    fi
    ;;
  successor:*)
    if [ -n "$successor" ]; then
      say "successor: job $successor continues ($why)"
    else
      say "stopping: no successor was submitted; submit the same command again to continue"
    fi
    ;;
  *) cancel_successor ;;
esac
exit "$code"
