#!/bin/bash
# Per-stage CPU profile of the event front end per frame (doc/performance.md):
# decode, buffer, motion, accumulation and D map on simulated sequences with
# events in both layouts, 346x260 (ecmd) and 752x480 (viode). The sequences
# are made once and kept in $E2VINS_BENCH_DIR.
set -euo pipefail
BUILD_DIR=${1:-build}
REPO=$(cd "$(dirname "$0")/../.." && pwd)
BIN="$BUILD_DIR/devel/lib/e2vins"
DURATION=${E2VINS_PROFILE_DURATION:-5}
WORK=${E2VINS_BENCH_DIR:-/tmp/e2vins_bench_profile}
export E2VINS_SIM_BIN="$BIN/e2vins_sim"
for layout in ecmd viode; do
  SEQ="$WORK/${layout}_high_s1_${DURATION}s"
  if [ ! -f "$SEQ/meta.json" ]; then
    rm -rf "$SEQ"
    "$REPO/tools/e2vins_sim" --layout "$layout" --level high --seed 1 --duration "$DURATION" --threads 1 \
      --out "$SEQ" >/dev/null 2>&1
  fi
  echo "--- $layout ($SEQ)"
  "$BIN/e2vins_profile_event_frontend" --seq "$SEQ"
done
