#!/bin/bash
# Installs what is missing, builds, runs every gtest, rostest and regression test, prints the
# ctest summary and a final "N passed, N failed" line; exits non-zero on any failure.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
scripts/install_deps.sh || exit 1
scripts/build.sh tests || { echo "build failed"; echo "0 passed, 1 failed"; exit 1; }
# lizard (PyPI, not packaged by Debian) for the function-length check, which then cross-checks its
# own counter against it; where PyPI cannot be reached the check uses its own counter alone.
if [ ! -x "$CLN_BUILD/venv/bin/lizard" ]; then
  { /usr/bin/python3 -m venv "$CLN_BUILD/venv" && "$CLN_BUILD/venv/bin/pip" install -q lizard; } >"$CLN_BUILD/venv.log" 2>&1 ||
    echo "test: lizard not installed from PyPI (see $CLN_BUILD/venv.log); function_length counts by itself"
fi
cln_source_devel
cd "$CLN_BUILD"
ctest --output-on-failure --timeout 1500 ${CTEST_ARGS:-} 2>&1 | tee "$CLN_BUILD/ctest.log"
rc=${PIPESTATUS[0]}
passed=$(grep -cE '^\s*[0-9]+/[0-9]+ Test +#[0-9]+: .* Passed' "$CLN_BUILD/ctest.log")
failed=$(grep -E '^\s*[0-9]+/[0-9]+ Test +#[0-9]+: .*(\*\*\*|Failed|Timeout|Not Run|Exception)' "$CLN_BUILD/ctest.log" | grep -cv '\*\*\*Skipped')
skipped=$(grep -cE '^\s*[0-9]+/[0-9]+ Test +#[0-9]+: .*\*\*\*Skipped' "$CLN_BUILD/ctest.log")
total=$(grep -cE '^\s*[0-9]+/[0-9]+ Test +#[0-9]+:' "$CLN_BUILD/ctest.log")
if [ "$total" -eq 0 ]; then echo "no test ran"; rc=1; failed=1; fi
[ "$rc" -ne 0 ] && [ "$failed" -eq 0 ] && failed=1
# the rostest wrappers keep the scoring tools' figures in their logs; show them once more
grep -h "^\[score\]" "$CLN_BUILD"/test_results/ceiling_lamp_nav/*.xml 2>/dev/null | sort -u || true
[ "$skipped" -gt 0 ] && echo "$skipped skipped (see above)"
echo "$passed passed, $failed failed"
exit $rc
