#!/usr/bin/env bash
# Configures and builds into build/ (Release, host-tuned unless SPHERO_NATIVE=OFF is given).
set -euo pipefail
cd "$(dirname "$0")/.."
native="${SPHERO_NATIVE:-ON}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSPHERO_NATIVE="$native" -DSPHERO_WERROR=ON >/dev/null
cmake --build build -j "$(nproc)"
