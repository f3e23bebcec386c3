#!/usr/bin/env bash
# Sets up, builds and runs the default test suite (everything but the long "validation" label).
# Extra arguments go to ctest, e.g. scripts/test.sh -L validation for the long physics checks.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
if [ $# -eq 0 ]; then set -- -LE validation; fi
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
