#!/bin/bash
# make bench: libFuzzer on the event decoder and the config loader, bounded
# time each (FUZZ_SECONDS, default 60). Builds a clang tree beside the build
# dir ($1), installing clang on demand. Prints executions/s and "no crash".
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
REPO=$(cd "$(dirname "$0")/../.." && pwd)
BUILD_DIR=$(realpath -m "${1:-$REPO/build}")
FUZZ_BUILD="$BUILD_DIR-fuzz"
SECONDS_EACH=${FUZZ_SECONDS:-60}

if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "fuzz: installing clang and libclang-rt-14-dev"
  SUDO=$([ "$(id -u)" = 0 ] || echo sudo)
  $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev >/dev/null
fi

cmake -S "$REPO" -B "$FUZZ_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=OFF \
  >"$FUZZ_BUILD.configure.log" 2>&1 || { cat "$FUZZ_BUILD.configure.log"; exit 1; }
cmake --build "$FUZZ_BUILD" --target fuzz_event_codec fuzz_config -j"${JOBS:-1}" >"$FUZZ_BUILD.build.log" 2>&1 \
  || { tail -40 "$FUZZ_BUILD.build.log"; exit 1; }
BIN="$FUZZ_BUILD/devel/lib/e2vins"  # catkin puts executables there

# Seed corpora: a few real packets and the shipped configs (calibration
# pointed at the camera file the fuzz target writes beside its input).
WORK=$(mktemp -d /tmp/e2vins_fuzz.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/events" "$WORK/config"
/usr/bin/python3 - "$WORK/events" "$REPO/tools/fault_inject" <<'PY'
import sys
sys.path.insert(0, sys.argv[2])
import event_wire
for n in (0, 1, 5, 40):
    events = [[(7 * i) % 346, (3 * i) % 260, 1600000000.0 + 1e-4 * i, i % 2] for i in range(n)]
    packet = event_wire.Packet(n, 1600000000.0, "davis", 260, 346, events)
    open("%s/seed_%d" % (sys.argv[1], n), "wb").write(event_wire.encode(packet))
PY
for f in "$REPO"/config/*/*_mono_imu.yaml; do
  sed -E 's/^(cam0_calib|event_calib):.*/\1: "cam0.yaml"/' "$f" >"$WORK/config/$(basename "$f")"
done

# An absurd allocation (e.g. a matrix with rows: 10^9 in a config) returns
# null as plain malloc would, and OpenCV turns that into an exception the
# loader reports; without this ASan aborts on the request itself.
export ASAN_OPTIONS=allocator_may_return_null=1:detect_leaks=1
status=0
for target in fuzz_event_codec fuzz_config; do
  corpus="$WORK/events"; [ $target = fuzz_config ] && corpus="$WORK/config"
  log="$WORK/$target.log"
  if [ ! -x "$BIN/$target" ]; then echo "$target: not built (see $FUZZ_BUILD.build.log)"; status=1; continue; fi
  if "$BIN/$target" -max_total_time="$SECONDS_EACH" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=131072 \
       -print_final_stats=1 -artifact_prefix="$FUZZ_BUILD/$target-" "$corpus" >"$log" 2>&1; then
    runs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+)/\1/p' "$log" | tail -1)
    rate=$(awk -v r="${runs:-0}" -v s="$SECONDS_EACH" 'BEGIN { printf "%.0f", r / s }')
    cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 || true)
    echo "$target: ${runs:-0} executions in ${SECONDS_EACH} s, ${rate} exec/s, ${cov:-cov: ?}, no crash"
  else
    cp "$log" "$FUZZ_BUILD/$target.log"
    echo "$target: CRASH or leak, artifact under $FUZZ_BUILD/$target-*, log $FUZZ_BUILD/$target.log"
    grep -E 'ERROR|SUMMARY|runtime error' "$log" | head -10 || true
    status=1
  fi
done
exit $status
