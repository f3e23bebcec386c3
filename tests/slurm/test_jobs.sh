#!/usr/bin/env bash
# The jobs/ scripts on a real SLURM: a private one-node cluster on loopback (one_node_slurm.sh)
# runs, side by side,
#   small    jobs/submit.sh of the small example sweep as one 2-rank job;
#   array    jobs/submit.sh of the small sweep in two shards: a job array and the merge after it;
#   requeue  a sweep longer than its one-minute limit: USR1 before the limit, checkpoints, the
#            job requeues itself (mpirun), again until the sweep is done;
#   chain    the same sweep continued by successor jobs (SPHERO_RESUBMIT=chain) under srun;
#   bad      an options file with a typo: exit 1, the reason in the log, no requeue;
#   stall    a "sweep" that stops at once without touching a task file: three runs, then it stops;
#   late     a "sweep" that finishes, then USR1 while the job reads the archive (SLURM may send
#            the limit's signal up to 60 s early): the job logs it and still completes;
#   failed   an archive with a task whose checkpoint is damaged: exit 3, the task named;
#   task     jobs/run_task.sbatch, the one-task script, still runs a task.
# The archives of small, array (merged), requeue and chain must equal, bit for bit (apart from
# wall-clock fields), those of direct mpirun runs of the same sweeps.
#
# Environment (set by CMake): SPHERO_SWEEP, SPHERO_ARCHIVE_TOOL, SPHERO_RUN_PROGRAM (sphero-run),
# SPHERO_MPIEXEC, SPHERO_PYTHON
# (with h5py). SPHERO_TEST_KEEP=1 keeps the scratch folder. Exit 0 passed, 1 failed, 77 skipped
# (no SLURM could be installed or started; the message says why).
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
jobs=$(cd "$here/../../jobs" && pwd)
# shellcheck source-path=SCRIPTDIR source=one_node_slurm.sh
source "$here/one_node_slurm.sh"

skip() {
  echo "SKIP: $*"
  exit 77
}
: "${SPHERO_SWEEP:?}" "${SPHERO_ARCHIVE_TOOL:?}" "${SPHERO_RUN_PROGRAM:?}"
# The jobs run in other folders.
SPHERO_SWEEP=$(realpath "$SPHERO_SWEEP") SPHERO_ARCHIVE_TOOL=$(realpath "$SPHERO_ARCHIVE_TOOL")
SPHERO_RUN_PROGRAM=$(realpath "$SPHERO_RUN_PROGRAM")
mpiexec=${SPHERO_MPIEXEC:-mpiexec}
python=${SPHERO_PYTHON:-/usr/bin/python3}
[ "$(id -u)" -eq 0 ] || skip "needs root (slurmd, munged as user munge, apt-get)"
"$python" -c 'import h5py' 2>/dev/null || skip "$python has no h5py to compare archives"

scratch=$(mktemp -d "${TMPDIR:-/tmp}/sphero-slurm-test.XXXXXX")
chmod 0755 "$scratch" # munged, running as user munge, must reach its socket inside
bg_pids=()
finish() {
  slurm_stop
  for p in "${bg_pids[@]}"; do kill "$p" 2>/dev/null; done
  if [ "${SPHERO_TEST_KEEP:-0}" = 1 ] || [ "${failures:-0}" -gt 0 ]; then
    echo "scratch folder kept: $scratch"
  else
    rm -rf "$scratch"
  fi
}
trap finish EXIT
trap 'exit 1' INT TERM

started=$(date +%s)
slurm_install || skip "no SLURM: $slurm_why"
slurm_start "$scratch/slurm" 16 || skip "SLURM did not start: $slurm_why"
echo "one-node SLURM up in $scratch/slurm ($(sinfo -h -o '%P %D %c CPUs %T'))"

export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export TMPDIR=$scratch
export SPHERO_SWEEP SPHERO_ARCHIVE_TOOL SPHERO_MPIRUN=$mpiexec
# Jobs share two cores here: without this every job's worker rank would be bound to core 1.
export SPHERO_MPIRUN_ARGS="--bind-to none"

passes=0 failures=0
ok() {
  echo "ok: $*"
  passes=$((passes + 1))
}
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}
check_log() { # check_log NAME FILE TEXT: FILE holds TEXT
  if grep -qF -- "$3" "$2" 2>/dev/null; then ok "$1: log says '$3'"; else fail "$1: no '$3' in $2"; fi
}
check_no_job_line() { # check_no_job_line NAME FILE WORD: no "sphero-job: <time> WORD" line
  if grep -qE -- "^sphero-job: [0-9: -]+ $3" "$2" 2>/dev/null; then
    fail "$1: a '$3' line in $2"
  else
    ok "$1: log has no '$3' line"
  fi
}
# job_field ID FIELD: a field of `scontrol show job` (kept MinJobAge, 300 s, after the end).
job_field() { scontrol show job "$1" 2>/dev/null | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n 1; }
check_job() { # check_job NAME ID STATE EXIT RESTARTS
  local s e r
  s=$(job_field "$2" JobState) e=$(job_field "$2" ExitCode) r=$(job_field "$2" Restarts)
  if [ "$s" = "$3" ] && [ "$e" = "$4" ] && [ "$r" = "$5" ]; then
    ok "$1: job $2 $s, exit $e, $r restarts"
  else
    fail "$1: job $2 is $s, exit $e, $r restarts; expected $3, exit $4, $5 restarts"
  fi
}
same_archives() { # same_archives NAME A B
  local out
  if out=$("$python" "$here/compare_archives.py" "$2" "$3" 2>&1); then
    ok "$1: $2 equals $3 (${out#  })"
  else
    fail "$1: $2 differs from $3:"
    echo "$out"
  fi
}

small=$jobs/examples/small.opts
mkdir -p "$scratch"/{ref,small,array,requeue,chain,bad,stall,late,failed,task}

# ---- the sweep longer than a one-minute limit -------------------------------------------------
# SLURM checks limits every 30 s: with --time=1 --signal=B:USR1@30 the signal comes at most about
# 30 s after a run starts, so a sweep of more than that is signalled at least once. Its strain
# is set from this build's speed here (sphero-sweep's speed probe) for about 40 s of work on one
# idle core; on a busy machine it takes longer and is requeued more often, with the same result.
timed="-N 256 -alpha 0,1 -phi 0.84 -gdot 1e-2 -transient 1 -sample_every 0.05 -block_samples 8 -progress_every 10"
# shellcheck disable=SC2086 # the options are words
probe=$("$SPHERO_SWEEP" $timed -strain 10 -dry_run -ranks 2 2>&1)
ns=$(printf '%s\n' "$probe" | sed -n 's/.* cost at \([0-9.]*\) ns.*/\1/p')
[ -n "$ns" ] || {
  fail "no speed in sphero-sweep -dry_run: $probe"
  exit 1
}
# Two tasks of 256 particles, gdot dt = 2e-4 strain per step: strain = 40 s * 2e-4 / (512 ns).
strain=$(awk -v ns="$ns" 'BEGIN { s = int(40 * 2e-4 / (512 * ns * 1e-9)); print (s < 20 ? 20 : s) }')
# shellcheck disable=SC2086
printf '%s\n' $timed -strain "$strain" -output timed.h5 | paste -d' ' - - >"$scratch/timed.opts"
echo "timed sweep: 2 tasks, N = 256, strain $strain each (speed $ns ns per particle-step here)"

# ---- a dry submission prints the plan and submits nothing ------------------------------------

cd "$scratch/small" || exit 1
"$jobs/submit.sh" -n -r 2 "$small" >dry.out 2>&1
dry=$?
if [ "$dry" -eq 0 ] && grep -q "dry run: nothing submitted" dry.out && grep -q "small.h5: 4 tasks" dry.out &&
  [ -z "$(squeue -h -o %i)" ]; then
  ok "submit.sh -n prints the plan (4 tasks, small.h5) and submits nothing"
else
  fail "submit.sh -n (exit $dry):"
  cat dry.out
fi

# ---- submissions: the long ones first ------------------------------------------------------------

cd "$scratch/requeue" || exit 1
requeue_id=$(sbatch --parsable -n 2 --time=1 --signal=B:USR1@30 "$jobs/sweep.sbatch" "$scratch/timed.opts")
echo "requeue: job $requeue_id"

cd "$scratch/chain" || exit 1
SPHERO_RESUBMIT=chain SPHERO_LAUNCHER=srun "$jobs/submit.sh" -r 2 -t 1 -s "--signal=B:USR1@30" \
  "$scratch/timed.opts" >submit.out 2>&1
chain_id=$(sed -n 's/^submitted job \([0-9]*\).*/\1/p' submit.out)
echo "chain: job $chain_id"

# The references, meanwhile: the same sweeps straight under mpirun.
cd "$scratch/ref" || exit 1
"$mpiexec" -n 2 --oversubscribe --bind-to none "$SPHERO_SWEEP" -options_file "$scratch/timed.opts" \
  >timed.log 2>&1 &
bg_pids+=($!)
timed_ref=$!
"$mpiexec" -n 2 --oversubscribe --bind-to none "$SPHERO_SWEEP" -options_file "$small" >small.log 2>&1
small_ref=$?

cd "$scratch/small" || exit 1
"$jobs/submit.sh" -r 2 "$small" >submit.out 2>&1
small_id=$(sed -n 's/^submitted job \([0-9]*\).*/\1/p' submit.out)
echo "small: job $small_id"

cd "$scratch/array" || exit 1
"$jobs/submit.sh" -r 2 -m small_merged.h5 "$jobs/examples/small_a0.opts" "$jobs/examples/small_a1.opts" \
  >submit.out 2>&1
array_id=$(sed -n 's/^submitted array \([0-9]*\).*/\1/p' submit.out)
merge_id=$(sed -n 's/.* merge job \([0-9]*\).*/\1/p' submit.out)
echo "array: job $array_id, merge job $merge_id"

cd "$scratch/bad" || exit 1
sed 's/^-alpha /-alphaa /' "$small" >typo.opts
bad_id=$(sbatch --parsable -n 2 "$jobs/sweep.sbatch" typo.opts)

cd "$scratch/stall" || exit 1
printf '#!/bin/sh\necho "a stand-in for sphero-sweep that stops at once, as if signalled"\nexit 75\n' >stuck
chmod +x stuck
stall_id=$(SPHERO_SWEEP=$PWD/stuck sbatch --parsable -n 2 "$jobs/sweep.sbatch" "$small")

cd "$scratch/late" || exit 1
printf '#!/bin/sh\necho "a stand-in for sphero-sweep that finishes at once"\nexit 0\n' >finished
# shellcheck disable=SC2016 # $SLURM_JOB_ID is the job's, expanded when the stand-in runs
printf '#!/bin/sh\ntrap "" USR1\nscancel --batch --signal=USR1 "$SLURM_JOB_ID"\nsleep 2\necho "2 finished, 0 failed, 0 to run"\n' >show
chmod +x finished show
late_id=$(SPHERO_SWEEP=$PWD/finished SPHERO_ARCHIVE_TOOL=$PWD/show sbatch --parsable -n 2 \
  "$jobs/sweep.sbatch" "$small")

cd "$scratch/failed" || exit 1
"$SPHERO_SWEEP" -options_file "$small" -max_hours 1e-9 >setup.log 2>&1 # the archive, nothing run
echo "not a checkpoint" >small.h5.tasks/a1_p0.8_g0.01_s1.h5.chk
failed_id=$(sbatch --parsable -n 2 "$jobs/sweep.sbatch" "$small")

cd "$scratch/task" || exit 1
task_id=$(SPHERO_RUN=$SPHERO_RUN_PROGRAM sbatch --parsable "$jobs/run_task.sbatch" -N 64 -alpha 1 \
  -phi 0.8 -gdot 1e-2 -strain 1 -transient 0.2 -sample_every 0.02 -block_samples 8 -output task.h5)

ids="$requeue_id $chain_id $small_id $array_id $merge_id $bad_id $stall_id $late_id $failed_id $task_id"
case " $ids " in *"  "*)
  fail "a submission gave no job id ($ids); see $scratch/*/submit.out"
  exit 1
  ;;
esac

# ---- wait for the queue to empty -------------------------------------------------------------

deadline=$(($(date +%s) + 600))
while [ -n "$(squeue -h -o %i 2>/dev/null)" ]; do
  if [ "$(date +%s)" -gt "$deadline" ]; then
    fail "jobs still queued after 600 s:"
    squeue
    break
  fi
  sleep 2
done
wait "$timed_ref"
timed_ref_code=$?
echo "queue empty after $(($(date +%s) - started)) s"

# ---- checks ------------------------------------------------------------------------------------

if [ "$small_ref" -ne 0 ] || [ "$timed_ref_code" -ne 0 ]; then
  fail "a reference run failed: see $scratch/ref/*.log"
fi

cd "$scratch/small" || exit 1
check_job small "$small_id" COMPLETED 0:0 0
check_log small "slurm-$small_id.out" "done: the sweep is complete (4 finished, 0 failed, 0 to run)"
same_archives small small.h5 "$scratch/ref/small.h5"

cd "$scratch/array" || exit 1
for i in 0 1; do
  check_log "array element $i" "slurm-${array_id}_$i.out" "done: the sweep is complete (2 finished, 0 failed, 0 to run)"
done
check_job merge "$merge_id" COMPLETED 0:0 0
check_log merge "slurm-$merge_id.out" "done: every task of every shard is in small_merged.h5"
same_archives array small_merged.h5 "$scratch/ref/small.h5"

cd "$scratch/requeue" || exit 1
restarts=$(job_field "$requeue_id" Restarts)
if [ "$(job_field "$requeue_id" JobState)" = COMPLETED ] && [ "${restarts:-0}" -ge 1 ]; then
  ok "requeue: job $requeue_id COMPLETED after $restarts requeues"
else
  fail "requeue: job $requeue_id is $(job_field "$requeue_id" JobState) after ${restarts:-?} requeues"
fi
log=slurm-$requeue_id.out
check_log requeue "$log" "USR1 received: passed to the sweep"
check_log requeue "$log" "sphero-sweep ended with 75 (stopped, every running task checkpointed)"
check_log requeue "$log" "requeueing job $requeue_id"
check_log requeue "$log" "run 1 on"
check_log requeue "$log" "done: the sweep is complete (2 finished, 0 failed, 0 to run)"
check_no_job_line requeue "$log" "stopping:"
same_archives requeue timed.h5 "$scratch/ref/timed.h5"

cd "$scratch/chain" || exit 1
runs=$(cat slurm-*.out 2>/dev/null | grep -c "sphero-job: .* job [0-9]* run [0-9]* on")
if [ "$runs" -ge 2 ]; then ok "chain: $runs runs in successive jobs"; else fail "chain: $runs runs (at least 2 expected)"; fi
check_log chain "slurm-$chain_id.out" "successor job"
check_log chain "slurm-$chain_id.out" "sphero-sweep ended with 75 (stopped, every running task checkpointed)"
check_log chain "slurm-$chain_id.out" "on 2 ranks (srun)"
last=$(grep -l "done: the sweep is complete (2 finished, 0 failed, 0 to run)" slurm-*.out 2>/dev/null | head -n 1)
if [ -n "$last" ]; then
  ok "chain: $last says the sweep is complete"
  check_log chain "$last" "cancelled"
else
  fail "chain: no log says the sweep is complete"
fi
same_archives chain timed.h5 "$scratch/ref/timed.h5"

cd "$scratch/bad" || exit 1
check_job bad "$bad_id" FAILED 1:0 0
check_log bad "slurm-$bad_id.out" "unknown option -alphaa"
check_log bad "slurm-$bad_id.out" "stopping: sphero-sweep refused the options or files"
check_no_job_line bad "slurm-$bad_id.out" "requeueing"

cd "$scratch/late" || exit 1
check_job late "$late_id" COMPLETED 0:0 0
check_log late "slurm-$late_id.out" "USR1 received after the sweep ended: nothing to pass on"
check_log late "slurm-$late_id.out" "done: the sweep is complete (2 finished, 0 failed, 0 to run)"

cd "$scratch/stall" || exit 1
check_job stall "$stall_id" FAILED 75:0 2
check_log stall "slurm-$stall_id.out" "stopping: 3 runs in a row crashed or changed no task file"
if [ "$(wc -l <small.h5.joblog)" -eq 3 ]; then ok "stall: three lines in small.h5.joblog"; else fail "stall: small.h5.joblog:" && cat small.h5.joblog; fi

cd "$scratch/failed" || exit 1
check_job failed "$failed_id" FAILED 3:0 0
check_log failed "slurm-$failed_id.out" "stopping: 1 task(s) failed: a1_p0.8_g0.01_s1"
check_log failed "slurm-$failed_id.out" "show small.h5"

cd "$scratch/task" || exit 1
check_job "run_task.sbatch" "$task_id" COMPLETED 0:0 0
if [ -s task.h5 ]; then ok "run_task.sbatch: task.h5 written"; else fail "run_task.sbatch: no task.h5"; fi

elapsed=$(($(date +%s) - started))
if [ "$failures" -gt 0 ]; then
  for f in "$scratch"/*/slurm-*.out; do
    echo "==== $f"
    cat "$f"
  done
fi
echo "slurm jobs test: $elapsed s"
echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
