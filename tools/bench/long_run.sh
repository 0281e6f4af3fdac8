#!/bin/bash
# make bench: a long simulator sequence (LONG_RUN_SECONDS, default 600 s;
# ecmd layout, level low, no events: with events the bag would be tens of GB)
# through e2vins_offline with its memory sampled every second from
# /proc/<pid>/status. Prints VmRSS after the first minute of data and at the
# end, the growth in % (target < 10 %) and the peak (VmHWM).
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
REPO=$(cd "$(dirname "$0")/../.." && pwd)
BUILD_DIR=$(realpath -m "${1:-$REPO/build}")
BIN="$BUILD_DIR/devel/lib/e2vins"
DURATION=${LONG_RUN_SECONDS:-600}
for exe in e2vins_sim e2vins_offline; do
  [ -x "$BIN/$exe" ] || { echo "long_run: $BIN/$exe not built"; exit 1; }
done
WORK=$(mktemp -d "${TMPDIR:-/tmp}/e2vins_long_run.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

t0=$(date +%s)
"$BIN/e2vins_sim" --layout ecmd --level low --seed 7 --duration "$DURATION" --no-events --out "$WORK/seq" \
  >"$WORK/sim.log" 2>&1 || { tail -5 "$WORK/sim.log"; exit 1; }
t1=$(date +%s)
echo "long_run: simulated ${DURATION} s (ecmd, level low, no events) in $((t1 - t0)) s, bag $(du -h "$WORK/seq/sequence.bag" | cut -f1)"

/usr/bin/python3 - "$BIN/e2vins_offline" "$WORK" <<'PY'
import re, subprocess, sys, threading, time
exe, work = sys.argv[1], sys.argv[2]
proc = subprocess.Popen([exe, "--config", work + "/seq/config/e2vins.yaml", "--bag", work + "/seq/sequence.bag",
                         "--out", work + "/out"], stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                        universal_newlines=True)
data_t = [0.0]
def follow():  # progress lines: "[e2vins_offline]   61.0 / 600.0 s ..."
    for line in proc.stderr:
        m = re.match(r"\[e2vins_offline\]\s+([0-9.]+) /", line)
        if m:
            data_t[0] = float(m.group(1))
reader = threading.Thread(target=follow, daemon=True)
reader.start()
def status(key):
    with open("/proc/%d/status" % proc.pid) as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0  # MB
samples, peak = [], 0.0
start = time.time()
while proc.poll() is None:
    try:
        samples.append((time.time() - start, data_t[0], status("VmRSS")))
        peak = max(peak, status("VmHWM"))
    except (OSError, TypeError):
        break
    time.sleep(1.0)
proc.wait()
reader.join(timeout=5)
wall = time.time() - start
if proc.returncode != 0 or not samples:
    print("long_run: e2vins_offline FAILED (exit %s)" % proc.returncode)
    sys.exit(1)
after_minute = [s for s in samples if s[1] >= 60.0] or samples
rss_1min, rss_end = after_minute[0][2], samples[-1][2]
growth = 100.0 * (rss_end - rss_1min) / rss_1min
data_end = max(s[1] for s in samples)
poses = sum(1 for _ in open(work + "/out/trajectory_tum.txt"))
print("long_run: %.0f s of data in %.0f s wall (%.1fx real time), %d poses" % (data_end, wall, data_end / wall, poses))
print("long_run: VmRSS after 1 min of data %.1f MB, at the end %.1f MB, growth %+.1f %% (target < 10 %%), peak VmHWM %.1f MB"
      % (rss_1min, rss_end, growth, peak))
with open(work + "/out/summary.json") as f:
    summary = f.read()
m = re.search(r'"resets":\s*([0-9]+)', summary)
print("long_run: resets %s; %s" % (m.group(1) if m else "?", "PASS" if growth < 10.0 else "FAIL: memory grows"))
sys.exit(0 if growth < 10.0 else 1)
PY
