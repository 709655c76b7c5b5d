#!/bin/bash
# The running stack's latency and CPU (test/bench/latency.test): for each camera mode, a probe
# nodelet plays a rendered drive at 30 fps into the vision and localization nodelets of one manager
# and reports the latency from each image's publication to the publication of its pose (p50 / p99 /
# max) and the manager process's CPU (user + system, % of one core). One line per resolution:
#   latency 352x288: p50 A ms, p99 B ms, max C ms over N images (M without a pose); CPU D % of one core
# Usage: scripts/bench_latency.sh [SECONDS (default 20)] [MODES (default "low vga high")]
# Figures only (nothing asserted): these machines are shared. Build directory: $CLN_BUILD.
set -euo pipefail
source "$(dirname "$0")/env.sh"
seconds=${1:-20}
modes=${2:-low vga high}
cmake --build "$CLN_BUILD" -j"$(nproc)" --target latency_bench >"$CLN_BUILD/bench_latency_build.log" 2>&1 ||
  { tail -n 40 "$CLN_BUILD/bench_latency_build.log"; exit 1; }
cln_source_devel
out="$CLN_BUILD/bench_latency.txt"
: >"$out"
for m in $modes; do
  rostest ceiling_lamp_nav latency.test mode:="$m" duration:="$seconds" output:="$out" \
    >"$CLN_BUILD/bench_latency_$m.log" 2>&1 || { tail -n 30 "$CLN_BUILD/bench_latency_$m.log"; exit 1; }
done
cat "$out"
