#!/bin/bash
# Simulates a short ecmd-layout sequence (level none), runs the offline runner
# in mode off, checks initialization, determinism (the estimator beside the
# front ends gives what --sequential gives, bit for bit, also in mode events
# on a dynamic sequence), the same events read as event_camera_msgs/EventPacket
# (mono and evt3), and an ATE bound read from tools/evaluate
# (SE(3)-aligned, % of path length).
set -euo pipefail
REPO=$1
DEVEL=$2
WORK=$(mktemp -d /tmp/e2vins_offline_e2e.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
export E2VINS_SIM_BIN="$DEVEL/lib/e2vins/e2vins_sim"
OFFLINE="$DEVEL/lib/e2vins/e2vins_offline"
MAX_ATE_PERCENT=${MAX_ATE_PERCENT:-2.0}

"$REPO/tools/e2vins_sim" --layout ecmd --level none --seed 3 --duration 20 --no-events --out "$WORK/seq" >/dev/null 2>&1
"$OFFLINE" --config "$WORK/seq/config/e2vins.yaml" --bag "$WORK/seq/sequence.bag" --out "$WORK/run_a" \
  --mode off --deterministic --quiet
"$OFFLINE" --config "$WORK/seq/config/e2vins.yaml" --bag "$WORK/seq/sequence.bag" --out "$WORK/run_b" \
  --mode off --deterministic --sequential --quiet
if ! cmp -s "$WORK/run_a/trajectory_tum.txt" "$WORK/run_b/trajectory_tum.txt"; then
  echo "FAIL: --deterministic runs differ (overlapped vs --sequential)"; exit 1
fi
"$REPO/tools/e2vins_sim" --layout ecmd --level high --seed 2 --duration 10 --out "$WORK/dyn" >/dev/null 2>&1
for run in overlapped sequential; do
  extra=""
  [ "$run" = sequential ] && extra="--sequential"
  "$OFFLINE" --config "$WORK/dyn/config/e2vins.yaml" --bag "$WORK/dyn/sequence.bag" --out "$WORK/dyn_$run" \
    --mode events --deterministic --quiet $extra
done
for f in trajectory_tum.txt weights.csv; do
  [ -s "$WORK/dyn_overlapped/$f" ] || { echo "FAIL: mode events wrote no $f"; exit 1; }
  cmp -s "$WORK/dyn_overlapped/$f" "$WORK/dyn_sequential/$f" ||
    { echo "FAIL: mode events $f differs between overlapped and --sequential"; exit 1; }
done
echo "offline e2e: overlapped and --sequential runs identical (mode off; mode events on level high)"

# The same events as event_camera_msgs/EventPacket (the current drivers'
# message): mono keeps nanosecond times, so its run is identical; evt3 keeps
# microseconds (and the counter wraps 4 s in): a monocular run is one draw,
# so that one only has to pass the same ATE bound.
EVENT_TOPIC=$(sed -nE 's/^event_topic: *"?([^"]*)"?.*/\1/p' "$WORK/dyn/config/e2vins.yaml")
for enc in mono evt3; do
  "$REPO/.venv/bin/python" "$REPO/test/offline_e2e/to_event_packets.py" "$WORK/dyn/sequence.bag" \
    "$WORK/dyn_$enc.bag" --topic "$EVENT_TOPIC" --encoding "$enc" >/dev/null
  "$OFFLINE" --config "$WORK/dyn/config/e2vins.yaml" --bag "$WORK/dyn_$enc.bag" --out "$WORK/dyn_$enc" \
    --mode events --deterministic --quiet
done
cmp -s "$WORK/dyn_overlapped/trajectory_tum.txt" "$WORK/dyn_mono/trajectory_tum.txt" ||
  { echo "FAIL: EventPacket mono run differs from the EventArray run"; exit 1; }
"$REPO/tools/evaluate" --out "$WORK/eval_evt3" --gt "$WORK/dyn/groundtruth.txt" --no-plots \
  "$WORK/dyn_overlapped" "$WORK/dyn_evt3" >/dev/null
"$REPO/.venv/bin/python" - "$WORK/dyn_overlapped" "$WORK/dyn_evt3" "$WORK/eval_evt3/results.json" \
  "$MAX_ATE_PERCENT" <<'PY' || exit 1
import json, sys
ref, evt3, results, bound = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
sa, sb = json.load(open(ref + "/summary.json")), json.load(open(evt3 + "/summary.json"))
ate = {r["path"].rstrip("/").split("/")[-1]: r["trajectory"]["ate_percent"] for r in json.load(open(results))["runs"]}
problems = []
if sb["event_packets"] != sa["event_packets"]:
    problems.append("%d packets, expected %d" % (sb["event_packets"], sa["event_packets"]))
if sb.get("dropped"):
    problems.append("dropped %s" % sb["dropped"])
if sb["resets"] or not sb["initialized"]:
    problems.append("initialized %s, %d resets" % (sb["initialized"], sb["resets"]))
if not ate["dyn_evt3"] <= bound:
    problems.append("ATE %.2f %% of the path (bound %.1f %%)" % (ate["dyn_evt3"], bound))
if problems:
    sys.exit("FAIL: EventPacket evt3 run: " + "; ".join(problems))
print("offline e2e: EventPacket mono identical; evt3 ATE %.2f %% of the path (EventArray %.2f %%)"
      % (ate["dyn_evt3"], ate["dyn_overlapped"]))
PY
grep -q '"initialized": true' "$WORK/run_a/summary.json" || { echo "FAIL: not initialized"; cat "$WORK/run_a/summary.json"; exit 1; }
init=$(sed -nE 's/.*"time_to_initialize_s": ([0-9.e+-]+).*/\1/p' "$WORK/run_a/summary.json")
# Tracks end on a moving camera: every cause is counted, and some tracks end.
"$REPO/.venv/bin/python" - "$WORK/run_a/summary.json" <<'PY' || exit 1
import json, sys
lost = json.load(open(sys.argv[1]))["tracks_lost"]
causes = ["no_match", "failed_flow_back", "crowded", "off_epipolar", "moving_against_camera"]
missing = [c for c in causes if not isinstance(lost.get(c), int) or lost[c] < 0]
if missing or sum(lost.values()) == 0:
    sys.exit("FAIL: summary.json tracks_lost %s (missing or all zero: %s)" % (lost, missing))
print("offline e2e: tracks lost by cause %s" % lost)
PY
"$REPO/tools/evaluate" --out "$WORK/eval" --gt "$WORK/seq/groundtruth.txt" --no-plots "$WORK/run_a" >/dev/null
ate=$("$REPO/.venv/bin/python" - "$WORK/eval/results.json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["runs"]
t = runs[0]["trajectory"]
print("%.4f %.4f" % (t["ate"]["rmse"], t["ate_percent"]))
PY
)
read -r ate_m ate_pct <<<"$ate"
echo "offline e2e: initialized after ${init} s, ATE RMSE ${ate_m} m = ${ate_pct} % of the path (bound ${MAX_ATE_PERCENT} %)"
awk -v a="$ate_pct" -v b="$MAX_ATE_PERCENT" 'BEGIN { exit !(a <= b) }' || { echo "FAIL: ATE above bound"; exit 1; }
