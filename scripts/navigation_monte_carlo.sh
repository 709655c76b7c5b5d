#!/bin/bash
# Closed-loop missions over many seeds (faculty lab_door, T-junction left and right): N seeds per
# mission from FIRST_SEED on, each a demo.launch run (the whole stack driving the simulator) on
# its own ROS master; writes doc/navigation_results.md (final pose error, time to goal, labels).
# Usage: scripts/navigation_monte_carlo.sh [N=20] [FIRST_SEED=1]   (build first: scripts/build.sh)
# Environment: NAV_MC_RATE (sim speed-up, 2), NAV_MC_MISSIONS (comma list), NAV_MC_OUT (report),
# NAV_MC_WORK (scenarios and logs, default $CLN_BUILD/navigation_monte_carlo).
set -euo pipefail
source "$(dirname "$0")/env.sh"
cln_source_devel
N="${1:-20}"
FIRST="${2:-1}"
LABEL="commit $(git -C "$CLN_ROOT" log -1 --format=%h 2>/dev/null || echo unknown)"
git -C "$CLN_ROOT" diff --quiet HEAD 2>/dev/null || LABEL="$LABEL + local changes"
exec /usr/bin/python3 "$CLN_ROOT/scripts/navigation_monte_carlo.py" --root "$CLN_ROOT" \
  --work "${NAV_MC_WORK:-$CLN_BUILD/navigation_monte_carlo}" --seeds "$N" --first "$FIRST" \
  --rate "${NAV_MC_RATE:-2}" ${NAV_MC_MISSIONS:+--missions "$NAV_MC_MISSIONS"} \
  --markdown "${NAV_MC_OUT:-$CLN_ROOT/doc/navigation_results.md}" --label "$LABEL"
