#!/bin/bash
# A junction (seed 6: braking from 2.4 s, at rest from 5.3 s to 14.6 s while
# traffic crosses), mode events:
#  - from the start of the bag: initialized at the latest 1.5 s into the
#    standstill, no reset, a pose for every frame after that;
#  - started during the standstill: initialized from rest within 1.5 s, no
#    reset, and the distance driven after the wait within 20 % of the truth
#    (the scale came from the IMU alone).
set -euo pipefail
REPO=$1
DEVEL=$2
WORK=$(mktemp -d /tmp/e2vins_junction_init.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
export E2VINS_SIM_BIN="$DEVEL/lib/e2vins/e2vins_sim"
OFFLINE="$DEVEL/lib/e2vins/e2vins_offline"

"$REPO/tools/e2vins_sim" --layout ecmd --level high --seed 6 --duration 18 --scenario junction_stop \
  --out "$WORK/seq" >/dev/null 2>&1
stopped=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['standstill']['stopped_from'])" \
  "$WORK/seq/meta.json")
start_at_rest=$(/usr/bin/python3 -c "print($stopped + 0.3)")
for run in from_start at_rest; do
  start=0
  [ "$run" = at_rest ] && start=$start_at_rest
  "$OFFLINE" --config "$WORK/seq/config/e2vins.yaml" --bag "$WORK/seq/sequence.bag" --out "$WORK/$run" \
    --mode events --deterministic --quiet --start "$start"
done
/usr/bin/python3 - "$WORK/seq" "$WORK" "$start_at_rest" <<'PY'
import csv, json, math, sys
seq, work, start_at_rest = sys.argv[1], sys.argv[2], float(sys.argv[3])
meta = json.load(open(seq + "/meta.json"))
t0, still = meta["start_time"], meta["standstill"]
def poses(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return [(float(r[0]) - t0, float(r[1]), float(r[2]), float(r[3])) for r in rows]
def path_after(p, t_from):
    p = [x for x in p if x[0] >= t_from]
    return sum(math.dist(a[1:], b[1:]) for a, b in zip(p, p[1:]))
ok = True
for run, limit in (("from_start", still["stopped_from"] + 1.5), ("at_rest", start_at_rest + 1.5)):
    s = json.load(open(f"{work}/{run}/summary.json"))
    p = poses(f"{work}/{run}/trajectory_tum.txt")
    gaps = [b[0] - a[0] for a, b in zip(p, p[1:])]
    accepted = [r["message"] for r in csv.DictReader(open(f"{work}/{run}/init_attempts.csv")) if r["accepted"] == "1"]
    first = p[0][0] if p else float("inf")
    print(f"junction {run}: first pose at {first:.2f} s (limit {limit:.2f}), {s['resets']} resets, "
          f"{len(p)} poses, largest gap {max(gaps) if gaps else -1:.2f} s, init: {accepted[:1]}")
    ok &= s["initialized"] and first <= limit and s["resets"] == 0 and bool(gaps) and max(gaps) < 0.5
    if run == "at_rest":
        ok &= bool(accepted) and "at rest" in accepted[0]
        est = path_after(p, still["moving_again"])
        truth = path_after(poses(seq + "/groundtruth.txt"), still["moving_again"])
        print(f"junction at_rest: {est:.2f} m driven after the wait, truth {truth:.2f} m")
        ok &= truth > 1.0 and abs(est / truth - 1.0) <= 0.20
sys.exit(0 if ok else 1)
PY
