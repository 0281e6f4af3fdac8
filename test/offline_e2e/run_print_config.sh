#!/bin/bash
# e2vins_offline --print-config: the printed config of each shipped config
# loads without warnings about unknown keys and prints itself again unchanged.
set -euo pipefail
source_dir=$1
devel=$2
runner=$devel/lib/e2vins/e2vins_offline
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for config in "$source_dir"/config/viode/viode_mono_imu.yaml "$source_dir"/config/ecmd/ecmd_left_mono_imu.yaml \
              "$source_dir"/config/euroc/euroc_mono_imu.yaml; do
  "$runner" "$config" --print-config >"$work/first.yaml" 2>"$work/first.err"
  "$runner" --config "$work/first.yaml" --print-config >"$work/second.yaml" 2>"$work/second.err"
  if grep -q "unknown key" "$work/second.err"; then
    echo "FAIL: $config: the printed config has keys the loader does not know:"; cat "$work/second.err"; exit 1
  fi
  if ! diff -u "$work/first.yaml" "$work/second.yaml"; then
    echo "FAIL: $config: printing the printed config changed it"; exit 1
  fi
  grep -q "^dynamicity_mode: " "$work/first.yaml" || { echo "FAIL: $config: no dynamicity_mode printed"; exit 1; }
  echo "ok: $config ($(grep -c ': ' "$work/first.yaml") keys)"
done
# Without --print-config a bag is still required.
if "$runner" "$source_dir/config/ecmd/ecmd_left_mono_imu.yaml" >/dev/null 2>"$work/usage.err"; then
  echo "FAIL: ran without --bag"; exit 1
fi
grep -q -- "--bag is required" "$work/usage.err" || { echo "FAIL: no '--bag is required' message"; exit 1; }
echo "print-config: ok"
