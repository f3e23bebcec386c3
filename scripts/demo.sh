#!/usr/bin/env bash
# Sets up, builds and runs one small task (N = 256, alpha = 1, phi = 0.85, strain 20) into
# demo/. Takes about half a minute once built; the paper defaults are N = 1024, strain 150.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build.sh
mkdir -p demo
build/bin/sphero-run -N 256 -alpha 1 -phi 0.85 -gdot 1e-3 -seed 1 \
  -strain 20 -transient 2 -sample_every 0.01 -progress_every 5 \
  -output demo/task.h5 "$@"
/usr/bin/python3 analysis/show_result.py demo/task.h5
