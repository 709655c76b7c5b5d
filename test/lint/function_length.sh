#!/bin/bash
# No function in src/ or include/ longer than 120 lines, as lizard counts them: functions a reader
# can hold in their head. lizard is a pip package (scripts/test.sh installs it into build/venv);
# without it the check cannot run: exit 77, which ctest reports as skipped.
root="${1:-$(dirname "$0")/../..}"
limit=120
lizard_cmd=""
if [ -n "${2:-}" ] && [ -x "$2" ]; then
  lizard_cmd="$2"
elif command -v lizard >/dev/null 2>&1; then
  lizard_cmd="lizard"
elif python3 -c 'import lizard' >/dev/null 2>&1; then
  lizard_cmd="python3 -m lizard"
elif /usr/bin/python3 -c 'import lizard' >/dev/null 2>&1; then
  lizard_cmd="/usr/bin/python3 -m lizard"
fi
if [ -z "$lizard_cmd" ]; then
  echo "function_length: lizard is not installed (pip install lizard); check not run"
  exit 77
fi
out=$($lizard_cmd -L $limit -C 100000 -a 100 -T nloc=100000 -w "$root/src" "$root/include" 2>/dev/null)
if [ -n "$out" ]; then
  echo "function_length: functions longer than $limit lines:"
  echo "$out"
  exit 1
fi
echo "function_length: no function in src/ or include/ is longer than $limit lines"
