#!/bin/bash
# Initialization on simulator data (scale within 2 %, gravity within 1 deg,
# by 3 s) on every level-none case, including those the unit test still
# leaves disabled; prints one line per case and the gtest verdicts.
BUILD_DIR=${1:-build}
"$BUILD_DIR/devel/lib/e2vins/test_estimator_init_sim" --gtest_also_run_disabled_tests 2>&1 \
  | grep -E '^\[ init \]|^\[  (     OK|FAILED  ) \]' || true
