#!/usr/bin/env bash
# One sphero-run task as a SLURM job that survives time limits: SLURM sends USR1 two minutes
# before the limit (--signal=B:USR1@120, to this batch shell), we pass it on, sphero-run writes a
# checkpoint and exits 75, and the job requeues itself; the requeued job continues bit for bit.
#
#   sbatch jobs/run_task.sbatch -alpha 4 -phi 0.905 -gdot 1e-5 -seed 1 -output a4.h5
#
# SPHERO_RUN points at the program (default build/bin/sphero-run in the submission directory).
#SBATCH --job-name=sphero-task
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
#SBATCH --open-mode=append
set -u
run=${SPHERO_RUN:-build/bin/sphero-run}
# Open MPI singletons started at the same moment on one node race for one session directory.
export OMPI_MCA_orte_tmpdir_base="${TMPDIR:-/tmp}/sphero-ompi-${SLURM_JOB_ID:-$$}"
mkdir -p "$OMPI_MCA_orte_tmpdir_base"
echo "run_task: job ${SLURM_JOB_ID:-?} restart ${SLURM_RESTART_COUNT:-0} on $(hostname): $run $*"

"$run" "$@" &
child=$!
# The shell must sit in `wait` (not in a foreground command) for the trap to run at once.
trap 'kill -USR1 "$child" 2>/dev/null' USR1 TERM
status=0
while :; do
  wait "$child"
  status=$?
  kill -0 "$child" 2>/dev/null || break  # wait returned for a trapped signal: wait again
done

if [ "$status" -eq 75 ] && [ -n "${SLURM_JOB_ID:-}" ]; then
  echo "run_task: checkpoint written; requeueing job $SLURM_JOB_ID"
  scontrol requeue "$SLURM_JOB_ID"
fi
exit "$status"
