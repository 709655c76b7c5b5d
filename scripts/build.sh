#!/bin/bash
# Configure and build the package standalone into build/ (devel space build/devel).
# Usage: scripts/build.sh [extra cmake targets...]
set -euo pipefail
source "$(dirname "$0")/env.sh"
cmake -S "$CLN_ROOT" -B "$CLN_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
  -DCATKIN_ENABLE_TESTING=ON >"$CLN_BUILD/cmake.log" 2>&1 || { tail -n 40 "$CLN_BUILD/cmake.log"; exit 1; }
jobs=$(nproc)
cmake --build "$CLN_BUILD" -j"$jobs"
for t in "$@"; do
  cmake --build "$CLN_BUILD" -j"$jobs" --target "$t"
done
