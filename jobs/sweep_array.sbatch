#!/usr/bin/env bash
# A sweep split into shards as a SLURM job array: element i runs the sweep of the i-th options
# file (each names its own archive with -output) through jobs/sweep.sbatch, with all of its
# behaviour: USR1 before the limit, checkpoints, requeue until the shard is done, the reasons to
# stop. Merge the shards' archives afterwards with jobs/merge.sbatch (jobs/submit.sh submits both).
#
#   sbatch --array=0-2 -n 8 jobs/sweep_array.sbatch a0.opts a1.opts a4.opts [-- OPTIONS]
#
# OPTIONS after `--` go to every shard's sphero-sweep (after its options file, so they win).
# The settings of jobs/sweep.sbatch apply (SPHERO_SWEEP, SPHERO_LAUNCHER, SPHERO_RANKS, ...),
# but SPHERO_RESUBMIT must stay requeue: a requeued element stays in the array, so a job that
# waits for the array (the merge) waits for every shard to be done.
#   SPHERO_JOBS_DIR  the folder of sweep.sbatch (default: jobs/ in the submission folder; SLURM
#                    runs a copy of this script from its spool, so it cannot look beside itself)
#SBATCH --job-name=sphero-shard
#SBATCH --ntasks=2
#SBATCH --time=24:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail

files=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do
  files+=("$1")
  shift
done
[ $# -eq 0 ] || shift # the --; what is left goes to every shard

say() { printf 'sphero-job: %s %s\n' "$(date '+%Y-%m-%d %H:%M:%S')" "$*"; }

index=${SLURM_ARRAY_TASK_ID:-}
if [ -z "$index" ]; then
  say "stopping: not an array element (no SLURM_ARRAY_TASK_ID); submit with sbatch --array=0-$((${#files[@]} - 1))"
  exit 1
fi
if [ "$index" -ge "${#files[@]}" ]; then
  say "stopping: array index $index but only ${#files[@]} options files were given"
  exit 1
fi
jobs_dir=${SPHERO_JOBS_DIR:-${SLURM_SUBMIT_DIR:-.}/jobs}
if [ ! -r "$jobs_dir/sweep.sbatch" ]; then
  say "stopping: no $jobs_dir/sweep.sbatch; set SPHERO_JOBS_DIR to the folder of the jobs scripts"
  exit 1
fi
say "array element $index of ${#files[@]}: shard ${files[index]}"
# exec keeps this shell's process, so the USR1 that SLURM sends it reaches sweep.sbatch's trap.
exec bash "$jobs_dir/sweep.sbatch" "${files[index]}" "$@"
