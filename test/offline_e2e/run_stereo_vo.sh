#!/bin/bash
# Stereo visual odometry (imu: 0) end to end: the simulator's stereo viode
# sequence with the IMU switched off in a copy of its config. Initialized,
# no reset, a pose for >= 95 % of the frames, ATE (SE3 alignment, no scale)
# and path length against the truth.
set -euo pipefail
REPO=$1
DEVEL=$2
WORK=$(mktemp -d /tmp/e2vins_stereo_vo.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
export E2VINS_SIM_BIN="$DEVEL/lib/e2vins/e2vins_sim"
OFFLINE="$DEVEL/lib/e2vins/e2vins_offline"

"$REPO/tools/e2vins_sim" --layout viode --level none --seed 3 --duration 12 --no-events --stereo \
  --out "$WORK/seq" >/dev/null 2>&1
sed -e 's/^imu: 1$/imu: 0/' "$WORK/seq/config/e2vins.yaml" > "$WORK/seq/config/e2vins_vo.yaml"
grep -q '^imu: 0$' "$WORK/seq/config/e2vins_vo.yaml"
"$OFFLINE" --config "$WORK/seq/config/e2vins_vo.yaml" --bag "$WORK/seq/sequence.bag" --out "$WORK/out" \
  --mode off --deterministic --quiet

# Mono without an IMU is refused with one line naming the config.
sed -e 's/^num_of_cam: 2$/num_of_cam: 1/' "$WORK/seq/config/e2vins_vo.yaml" > "$WORK/seq/config/e2vins_mono.yaml"
if "$OFFLINE" --config "$WORK/seq/config/e2vins_mono.yaml" --bag "$WORK/seq/sequence.bag" --out "$WORK/mono" \
     --mode off --quiet 2> "$WORK/mono.err"; then
  echo "imu: 0 with one camera was not refused"; exit 1
fi
grep -q "e2vins_mono.yaml: imu: 0 with num_of_cam: 1" "$WORK/mono.err" || { cat "$WORK/mono.err"; exit 1; }

/usr/bin/python3 - "$WORK/seq" "$WORK/out" <<'PY'
import json, math, sys
seq, out = sys.argv[1], sys.argv[2]
def tum(path):
    return [[float(x) for x in l.split()[:4]] for l in open(path) if l.strip() and not l.startswith("#")]
def interp(rows, t):
    lo, hi = 0, len(rows) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if rows[mid][0] <= t else (lo, mid)
    a, b = rows[lo], rows[hi]
    w = 0.0 if b[0] == a[0] else min(1.0, max(0.0, (t - a[0]) / (b[0] - a[0])))
    return [a[i] + w * (b[i] - a[i]) for i in (1, 2, 3)]
def rotate(q, v):  # q = (w, x, y, z), unit
    w, x, y, z = q
    R = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return [sum(R[i][j] * v[j] for j in range(3)) for i in range(3)]
def rigid_ate(e, g):
    # Horn's closed form: the rotation is the top eigenvector of a 4x4
    # symmetric matrix (power iteration on a shift that makes it positive).
    n = len(e)
    me = [sum(p[i] for p in e) / n for i in range(3)]
    mg = [sum(p[i] for p in g) / n for i in range(3)]
    a = [[p[i] - me[i] for i in range(3)] for p in e]
    b = [[p[i] - mg[i] for i in range(3)] for p in g]
    S = [[sum(u[i] * v[j] for u, v in zip(a, b)) for j in range(3)] for i in range(3)]
    (xx, xy, xz), (yx, yy, yz), (zx, zy, zz) = S
    N = [[xx + yy + zz, yz - zy, zx - xz, xy - yx],
         [yz - zy, xx - yy - zz, xy + yx, zx + xz],
         [zx - xz, xy + yx, -xx + yy - zz, yz + zy],
         [xy - yx, zx + xz, yz + zy, -xx - yy + zz]]
    shift = math.sqrt(sum(v * v for row in N for v in row))
    q = [1.0, 0.1, 0.1, 0.1]
    for _ in range(20000):
        q = [sum(N[i][j] * q[j] for j in range(4)) + shift * q[i] for i in range(4)]
        norm = math.sqrt(sum(v * v for v in q))
        q = [v / norm for v in q]
    sq = [sum((r - t) ** 2 for r, t in zip(rotate(q, u), v)) for u, v in zip(a, b)]
    return math.sqrt(sum(sq) / n)
est, gt = tum(out + "/trajectory_tum.txt"), tum(seq + "/groundtruth.txt")
summary = json.load(open(out + "/summary.json"))
frames = summary["frames"]
e = [r[1:4] for r in est]
g = [interp(gt, r[0]) for r in est]
ate = rigid_ate(e, g)
path_est = sum(math.dist(p, q) for p, q in zip(e, e[1:]))
path_gt = sum(math.dist(p, q) for p, q in zip(g, g[1:]))
coverage = len(est) / frames if frames else 0.0
print(f"stereo VO: {len(est)} poses of {frames} frames ({100 * coverage:.1f} %), {summary['resets']} resets, "
      f"ATE {ate:.3f} m over {path_gt:.1f} m, path length ratio {path_est / path_gt:.4f}")
ok = summary["initialized"] and summary["resets"] == 0 and coverage >= 0.95
ok &= ate < 0.01 * path_gt and abs(path_est / path_gt - 1) < 0.02
sys.exit(0 if ok else 1)
PY
