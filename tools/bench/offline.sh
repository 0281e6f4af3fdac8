#!/bin/bash
# Offline runner speed on the 752x480 (viode) layout with 150 features:
# real-time factor and median per-frame solve time in modes off and events,
# and their ratio, measured in this one run; also mode off with --sequential
# (estimator on the reading thread) for the gain of running it beside.
set -euo pipefail
BUILD_DIR=${1:-build}
REPO=$(cd "$(dirname "$0")/../.." && pwd)
BIN="$BUILD_DIR/devel/lib/e2vins"
DURATION=${E2VINS_BENCH_DURATION:-20}
WORK=${E2VINS_BENCH_DIR:-/tmp/e2vins_bench_offline}
SEQ="$WORK/viode_high_s1"
export E2VINS_SIM_BIN="$BIN/e2vins_sim"
if [ ! -f "$SEQ/meta.json" ] || ! grep -q "\"duration\": $DURATION" "$SEQ/meta.json" 2>/dev/null; then
  rm -rf "$SEQ"
  "$REPO/tools/e2vins_sim" --layout viode --level high --seed 1 --duration "$DURATION" --out "$SEQ" >/dev/null 2>&1
fi
declare -A solve rtf
for run in off events off_sequential; do
  mode=${run%_sequential}
  extra=""
  [ "$run" != "$mode" ] && extra="--sequential"
  "$BIN/e2vins_offline" --config "$SEQ/config/e2vins.yaml" --bag "$SEQ/sequence.bag" --out "$WORK/run_$run" \
    --mode "$mode" --quiet $extra
  read -r solve[$run] rtf[$run] < <("$REPO/.venv/bin/python" - "$WORK/run_$run/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("%.2f %.2f" % (s["median_solve_ms"], s["real_time_factor"]))
PY
)
  target=""
  [ "$run" = off ] && target=" (target >= 3)"
  echo "offline viode 752x480 mode $mode${extra:+ $extra}: real-time factor ${rtf[$run]}x$target, median solve ${solve[$run]} ms"
done
awk -v a="${rtf[off]}" -v b="${rtf[off_sequential]}" \
  'BEGIN { printf "offline mode off, estimator beside the front ends vs --sequential: %.2fx faster\n", (b > 0 ? a / b : 0) }'
awk -v a="${solve[events]}" -v b="${solve[off]}" \
  'BEGIN { printf "offline solve time events/off: %.2f (target <= 1.6)\n", (b > 0 ? a / b : 0) }'
