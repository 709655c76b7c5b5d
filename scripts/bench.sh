#!/bin/bash
# Builds and runs the benchmarks and ends with one summary line per resolution (the last one for
# 352x288):
#   pipeline 352x288: X us/frame = Y x floor; OpenCV composition Z us (W x slower) | accuracy ...
# X is BM_Pipeline (the per-frame vision path: LampPipeline = detector + tracker, recovery on, on
# a frame with two full lamps and one partial lamp), the floor is BM_ReadFrame (summing every byte
# of the frame once) and Z is BM_OpenCvComposition, all measured in the same run of
# bench/bench_vision.cpp; the accuracy counters (err_mean_px, err_max_px, theta_max_deg on fully
# visible lamps) follow for both. Figures are CPU time per iteration (these machines are shared:
# wall time includes waiting for a core), read from Google Benchmark's JSON output.
# Before the summary: the whole vision table (naive and composed OpenCV pipelines, remap, connected
# components), bench_tracker (the tracking back ends) and bench_localization (one image's
# association + filter update with 2, 10 and 50 lamps in view), and the running stack's latency
# and CPU (scripts/bench_latency.sh: test/bench/latency.test at each resolution, 30 fps), whose
# figures are appended to the summary lines:
#   ...; latency p50 A / p99 B / max C ms, manager CPU D % of one core at 30 fps
# (CLN_BENCH_LATENCY_SECONDS, default 20, per resolution; 0 skips it). doc/performance.md explains them.
# Usage: scripts/bench.sh [--benchmark_min_time=SECONDS] [other Google Benchmark options]
# Build directory: $CLN_BUILD (default build/).
set -euo pipefail
source "$(dirname "$0")/env.sh"
cmake -S "$CLN_ROOT" -B "$CLN_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
  -DCATKIN_ENABLE_TESTING=ON >"$CLN_BUILD/cmake.log" 2>&1 || { tail -n 40 "$CLN_BUILD/cmake.log"; exit 1; }
cmake --build "$CLN_BUILD" -j"$(nproc)" --target bench_vision bench_tracker bench_localization
bench_bin() {
  local bin="$CLN_BUILD/devel/lib/ceiling_lamp_nav/$1"
  [ -x "$bin" ] || bin="$(find "$CLN_BUILD" -name "$1" -type f -perm -u+x | head -n 1)"
  [ -x "$bin" ] || { echo "bench.sh: $1 was not built (looked in $CLN_BUILD)" >&2; exit 1; }
  echo "$bin"
}
args=("$@")
[ ${#args[@]} -eq 0 ] && args=(--benchmark_min_time=0.5)
out_dir="$(mktemp -d)"
trap 'rm -rf "$out_dir"' EXIT
json="$out_dir/bench_vision.json"
"$(bench_bin bench_vision)" --benchmark_counters_tabular=true --benchmark_out="$json" \
  --benchmark_out_format=json "${args[@]}"
echo
"$(bench_bin bench_tracker)" --benchmark_counters_tabular=true "${args[@]}"
echo
"$(bench_bin bench_localization)" --benchmark_counters_tabular=true "${args[@]}"
echo
latency="$out_dir/bench_latency.txt"
: >"$latency"
if [ "${CLN_BENCH_LATENCY_SECONDS:-20}" != 0 ]; then
  echo "latency: scripts/bench_latency.sh ${CLN_BENCH_LATENCY_SECONDS:-20} (three rostests, about a minute each)"
  "$CLN_ROOT/scripts/bench_latency.sh" "${CLN_BENCH_LATENCY_SECONDS:-20}" >"$out_dir/bench_latency.log" 2>&1 ||
    { tail -n 30 "$out_dir/bench_latency.log"; exit 1; }
  cp "$CLN_BUILD/bench_latency.txt" "$latency"
fi
python3 - "$json" "$latency" <<'EOF'
import json
import re
import sys

with open(sys.argv[1]) as f:
    runs = {b["name"]: b for b in json.load(f)["benchmarks"] if b.get("run_type", "iteration") == "iteration"}
TO_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def get(name):
    if name not in runs:
        sys.exit("bench.sh: %s missing from the bench_vision output (a --benchmark_filter?)" % name)
    return runs[name]


def cpu_us(b):
    return b["cpu_time"] * TO_US[b.get("time_unit", "ns")]


LATENCY = {}
with open(sys.argv[2]) as f:
    for line in f:
        m = re.match(r"latency (\d+x\d+): p50 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms .*CPU ([\d.]+) %", line)
        if m:
            LATENCY[m.group(1)] = "; latency p50 %s / p99 %s / max %s ms, manager CPU %s %% of one core at 30 fps" % m.groups()[1:]


def accuracy(b):
    return " ".join("%s=%.3f" % (k, b[k]) for k in ("err_mean_px", "err_max_px", "theta_max_deg") if k in b)


for width, height in ((176, 144), (640, 480), (352, 288)):
    ours, floor, cv = (get("%s/%d" % (n, width)) for n in ("BM_Pipeline", "BM_ReadFrame", "BM_OpenCvComposition"))
    x, f, z = cpu_us(ours), cpu_us(floor), cpu_us(cv)
    print("pipeline %dx%d: %.1f us/frame = %.1f x floor; OpenCV composition %.1f us (%.1f x slower)%s"
          " | ours %s | OpenCV %s" % (width, height, x, x / f, z, z / x, LATENCY.get("%dx%d" % (width, height), ""),
                                      accuracy(ours), accuracy(cv)))
EOF
