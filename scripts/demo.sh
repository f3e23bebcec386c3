#!/usr/bin/env bash
# Sets up, builds and runs the built-in default sweep (8 tasks: N = 256, alpha 0 and 1, phi 0.8
# and 0.85, gdot 1e-3 and 4e-4, strain 20) with mpirun on this machine's cores into
# demo/default_sweep.h5, then prints its table of results. About two minutes on 2 cores once
# built. Run it again to continue a sweep that was interrupted (Ctrl-C checkpoints and stops).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p demo
cd demo
# One rank more than cores: rank 0 only schedules and sleeps while it waits (it uses well under
# 1% of a core), so every core runs a task.
ranks=$(( $(nproc) + 1 ))
status=0
mpirun -np "$ranks" --oversubscribe ../build/bin/sphero-sweep || status=$?
if [ "$status" -ne 0 ]; then
  echo "demo: sphero-sweep exited with $status (75: stopped, run scripts/demo.sh again to continue)"
  exit "$status"
fi
../build/bin/sphero-archive show default_sweep.h5
