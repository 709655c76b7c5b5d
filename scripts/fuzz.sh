#!/bin/bash
# Builds and runs one libFuzzer target of fuzz/ (clang-14, -fsanitize=fuzzer,address,undefined)
# in build-fuzz/, under nice -n 19, and appends the run to fuzz/RUNS.md.
# Usage: scripts/fuzz.sh TARGET SECONDS   fuzz; the corpus grows in build-fuzz/corpus/TARGET (seeded
#                                         from fuzz/corpus/TARGET), crashes go to build-fuzz/artifacts/TARGET/
#        scripts/fuzz.sh --merge TARGET   minimise build-fuzz/corpus/TARGET into fuzz/corpus/TARGET
#                                         (-merge=1: only inputs that add coverage are copied)
#        scripts/fuzz.sh --list           the targets
# Targets: map scenario error_map camera_info detector localizer bag (doc/testing.md, "Fuzzing").
set -euo pipefail
cd "$(dirname "$0")/.."
CLN_BUILD="${CLN_FUZZ_BUILD:-$PWD/build-fuzz}"
source scripts/env.sh
TARGETS="map scenario error_map camera_info detector localizer bag"
usage() { sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[ $# -ge 1 ] || usage
if [ "$1" = "--list" ]; then echo "$TARGETS"; exit 0; fi
merge=0
if [ "$1" = "--merge" ]; then merge=1; shift; fi
target="${1:-}"
echo " $TARGETS " | grep -q " $target " || { echo "fuzz: unknown target '$target' (one of: $TARGETS)" >&2; exit 2; }
seconds="${2:-}"
if [ "$merge" -eq 0 ] && ! [[ "$seconds" =~ ^[0-9]+$ ]]; then usage; fi

mkdir -p "$CLN_BUILD"
if [ ! -f "$CLN_BUILD/CMakeCache.txt" ]; then
  cmake -S . -B "$CLN_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCLN_FUZZ=ON -DCATKIN_ENABLE_TESTING=OFF \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 >"$CLN_BUILD/cmake.log" 2>&1 ||
    { tail -n 30 "$CLN_BUILD/cmake.log"; exit 1; }
fi
# CLN_FUZZ_NO_BUILD=1: run the binary as built (e.g. while another build runs in build-fuzz)
if [ -z "${CLN_FUZZ_NO_BUILD:-}" ]; then
  nice cmake --build "$CLN_BUILD" -j"$(nproc)" --target "fuzz_$target" >"$CLN_BUILD/build_$target.log" 2>&1 ||
    { tail -n 30 "$CLN_BUILD/build_$target.log"; exit 1; }
fi
bin="$CLN_BUILD/devel/lib/ceiling_lamp_nav/fuzz_$target"
seeds="fuzz/corpus/$target"
work="$CLN_BUILD/corpus/$target"
artifacts="$CLN_BUILD/artifacts/$target"
mkdir -p "$work" "$artifacts"
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:print_stacktrace=1:detect_leaks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"

if [ "$merge" -eq 1 ]; then
  nice -n 19 "$bin" -merge=1 "$seeds" "$work" 2>&1 | tail -n 3
  echo "fuzz: $seeds now holds $(ls "$seeds" | wc -l) inputs, $(du -sk "$seeds" | cut -f1) KB"
  exit 0
fi

log="$CLN_BUILD/fuzz_${target}_$(date -u +%Y%m%dT%H%M%S).log"
start=$(date +%s)
set +e
nice -n 19 "$bin" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2560 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$work" "$seeds" >"$log" 2>&1
rc=$?
set -e
elapsed=$(( $(date +%s) - start ))
execs=$(grep -oE "^stat::number_of_executed_units: *[0-9]+" "$log" | tail -n 1 | grep -oE "[0-9]+$" || true)
[ -n "$execs" ] || execs=$(grep -oE '^#[0-9]+' "$log" | tail -n 1 | tr -d '#')
result="no crash"
[ "$rc" -ne 0 ] && result="FAILED (exit $rc, $(grep -m1 -oE 'ERROR: [A-Za-z]+: [^ ]+( [^ ]+)?|SUMMARY: .*' "$log" || echo see log))"
row="| $(date -u +%Y-%m-%d) | $target | $elapsed | ${execs:-0} | $(ls "$work" | wc -l) | $result |"
echo "$row" >>fuzz/RUNS.md
echo "fuzz: $row"
echo "fuzz: log $log"
exit $rc
