#!/bin/bash
# Builds and runs the vision benchmark (bench/bench_vision.cpp) and prints its table: the per-frame
# vision path against the naive and the composed OpenCV pipelines at 176x144, 352x288, 640x480,
# with accuracy counters (err_mean_px, err_max_px, theta_max_deg on fully visible lamps), plus the
# memory-read floor, ViSP vs OpenCV remap and connected components.
# Usage: scripts/bench.sh [--benchmark_min_time=SECONDS] [other Google Benchmark options]
# Build directory: $CLN_BUILD (default build/). Compare the CPU column on a loaded machine.
set -euo pipefail
source "$(dirname "$0")/env.sh"
cmake -S "$CLN_ROOT" -B "$CLN_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
  -DCATKIN_ENABLE_TESTING=ON >"$CLN_BUILD/cmake.log" 2>&1 || { tail -n 40 "$CLN_BUILD/cmake.log"; exit 1; }
cmake --build "$CLN_BUILD" -j"$(nproc)" --target bench_vision
bin="$CLN_BUILD/devel/lib/ceiling_lamp_nav/bench_vision"
[ -x "$bin" ] || bin="$(find "$CLN_BUILD" -name bench_vision -type f -perm -u+x | head -n 1)"
args=("$@")
[ ${#args[@]} -eq 0 ] && args=(--benchmark_min_time=0.5)
"$bin" --benchmark_counters_tabular=true "${args[@]}"
