#!/bin/bash
# Installs what is missing, builds, runs the tests, prints the ctest summary and a final
# "N passed, N failed" line; exits non-zero on any failure.
# Usage: scripts/test.sh                  normal build (build/): every gtest, rostest and regression
#        scripts/test.sh --sanitize       AddressSanitizer + UBSan build (build-sanitize/): every test
#        scripts/test.sh --sanitize-unit  the same build, unit tests only (gtests, fuzz corpus replays)
#        scripts/test.sh --ci             the normal run, then --sanitize-unit (what .ci/run does): a
#                                         summary line per run, the last line their total
# CTEST_ARGS (e.g. "-R faculty_corridor") narrows every run. Sanitizer reports of any process (also
# nodelet managers and nodes started by roslaunch) land in build-sanitize/sanitizer_reports/ and
# count as failures (doc/testing.md, "Sanitizers").
set -uo pipefail
cd "$(dirname "$0")/.."
mode="${1:-normal}"
case "$mode" in
  normal | --sanitize | --sanitize-unit | --ci) ;;
  *) sed -n '4,11p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
source scripts/env.sh
scripts/install_deps.sh || exit 1
TOTAL_PASSED=0
TOTAL_FAILED=0

# lizard (PyPI, not packaged by Debian) for the function-length check, which then cross-checks its
# own counter against it; where PyPI cannot be reached the check uses its own counter alone.
install_lizard() {
  if [ ! -x "$CLN_BUILD/venv/bin/lizard" ]; then
    { /usr/bin/python3 -m venv "$CLN_BUILD/venv" && "$CLN_BUILD/venv/bin/pip" install -q lizard; } >"$CLN_BUILD/venv.log" 2>&1 ||
      echo "test: lizard not installed from PyPI (see $CLN_BUILD/venv.log); function_length counts by itself"
  fi
}

# run_ctest NAME [ctest args...]: ctest in $CLN_BUILD; sets PASSED FAILED RC, adds to the totals.
run_ctest() {
  local name="$1"
  shift
  (cd "$CLN_BUILD" && ctest --output-on-failure --timeout 1500 "$@" ${CTEST_ARGS:-}) 2>&1 | tee "$CLN_BUILD/ctest.log"
  RC=${PIPESTATUS[0]}
  local log="$CLN_BUILD/ctest.log" skipped total
  PASSED=$(grep -cE '^\s*[0-9]+/[0-9]+ Test +#[0-9]+: .* Passed' "$log")
  FAILED=$(grep -E '^\s*[0-9]+/[0-9]+ Test +#[0-9]+: .*(\*\*\*|Failed|Timeout|Not Run|Exception)' "$log" | grep -cv '\*\*\*Skipped')
  skipped=$(grep -cE '^\s*[0-9]+/[0-9]+ Test +#[0-9]+: .*\*\*\*Skipped' "$log")
  total=$(grep -cE '^\s*[0-9]+/[0-9]+ Test +#[0-9]+:' "$log")
  if [ "$total" -eq 0 ]; then echo "$name: no test ran"; RC=1; FAILED=1; fi
  [ "$RC" -ne 0 ] && [ "$FAILED" -eq 0 ] && FAILED=1
  # the rostest wrappers keep the scoring tools' figures in their logs; show them once more
  grep -h "^\[score\]" "$CLN_BUILD"/test_results/ceiling_lamp_nav/*.xml 2>/dev/null | sort -u || true
  [ "$skipped" -gt 0 ] && echo "$name: $skipped skipped (see above)"
}

normal_run() {
  CLN_BUILD="$CLN_ROOT/build"
  scripts/build.sh tests || { echo "build failed"; echo "normal: 0 passed, 1 failed"; TOTAL_FAILED=$((TOTAL_FAILED + 1)); return 1; }
  install_lizard
  cln_source_devel
  run_ctest normal
  echo "normal: $PASSED passed, $FAILED failed"
  TOTAL_PASSED=$((TOTAL_PASSED + PASSED))
  TOTAL_FAILED=$((TOTAL_FAILED + FAILED))
  return "$RC"
}

# sanitize_run all|unit: the CLN_SANITIZE build in build-sanitize/ (its own devel space).
sanitize_run() {
  local scope="$1" start
  start=$(date +%s)
  export CLN_BUILD="$CLN_ROOT/build-sanitize"
  export ROS_HOME="$CLN_BUILD/ros_home" ROS_LOG_DIR="$CLN_BUILD/ros_home/log"
  mkdir -p "$ROS_LOG_DIR"
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  mkdir -p "$CLN_BUILD"
  cmake -S "$CLN_ROOT" -B "$CLN_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCLN_SANITIZE=ON \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON \
    "${launcher[@]}" >"$CLN_BUILD/cmake.log" 2>&1 ||
    { tail -n 40 "$CLN_BUILD/cmake.log"; echo "sanitize: 0 passed, 1 failed"; TOTAL_FAILED=$((TOTAL_FAILED + 1)); return 1; }
  local targets=(all tests) filter=()
  if [ "$scope" = unit ]; then
    targets=(sanitize_unit)
    filter=(-R '_gtest_|^fuzz_corpus_')
  fi
  cmake --build "$CLN_BUILD" -j"$(nproc)" --target "${targets[@]}" ||
    { echo "sanitizer build failed"; echo "sanitize: 0 passed, 1 failed"; TOTAL_FAILED=$((TOTAL_FAILED + 1)); return 1; }
  [ "$scope" = all ] && install_lizard
  cln_source_devel
  local reports="$CLN_BUILD/sanitizer_reports"
  rm -rf "$reports" "$CLN_BUILD/sanitizer_reports_not_counted" && mkdir -p "$reports"
  # halt on the first report, with its stack; every process writes its reports to $reports
  # (file names asan.<executable>.<pid>); suppressions, each with its reason: test/sanitize/asan.supp
  # (a use-after-free inside Debian's nodelet library at exit) and test/sanitize/lsan.supp (ROS's
  # and the Python interpreter's one-time allocations)
  export ASAN_OPTIONS="halt_on_error=1:print_stacktrace=1:detect_leaks=1:log_exe_name=1:log_path=$reports/asan:suppressions=$CLN_ROOT/test/sanitize/asan.supp"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$reports/ubsan"
  export LSAN_OPTIONS="suppressions=$CLN_ROOT/test/sanitize/lsan.supp:print_suppressions=0"
  run_ctest "sanitize" "${filter[@]}"
  unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
  # rosbag record (Debian's, not built here) keeps each subscriber alive through a shared_ptr in
  # its own callback, a cycle it never breaks: a leak at its exit that LeakSanitizer reports as
  # indirect leaks whose stacks end inside the uninstrumented library. Leak-only reports of that
  # executable are listed, not counted; any other report of it is.
  local f
  for f in "$reports"/asan.record.*; do
    [ -e "$f" ] || continue
    if grep -q "ERROR: LeakSanitizer" "$f" && ! grep -q "ERROR: AddressSanitizer" "$f" && ! grep -q "Direct leak" "$f"; then
      echo "sanitize: not counted (rosbag record's subscriber cycle at exit, see scripts/test.sh): $f"
      mkdir -p "$CLN_BUILD/sanitizer_reports_not_counted" && mv "$f" "$CLN_BUILD/sanitizer_reports_not_counted/"
    fi
  done
  local n
  n=$(find "$reports" -type f | wc -l)
  if [ "$n" -gt 0 ]; then
    echo "sanitize: $n sanitizer report(s) in $reports:"
    for f in "$reports"/*; do echo "--- $f"; head -n 40 "$f"; done
    FAILED=$((FAILED + n))
    RC=1
  else
    echo "sanitize: no sanitizer report"
  fi
  echo "sanitize ($scope, $(( $(date +%s) - start )) s with the build): $PASSED passed, $FAILED failed"
  TOTAL_PASSED=$((TOTAL_PASSED + PASSED))
  TOTAL_FAILED=$((TOTAL_FAILED + FAILED))
  return "$RC"
}

rc=0
case "$mode" in
  normal) normal_run || rc=1 ;;
  --sanitize) sanitize_run all || rc=1 ;;
  --sanitize-unit) sanitize_run unit || rc=1 ;;
  --ci)
    normal_run || rc=1
    sanitize_run unit || rc=1
    ;;
esac
echo "$TOTAL_PASSED passed, $TOTAL_FAILED failed"
exit $rc
