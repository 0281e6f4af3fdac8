#!/bin/bash
# catkin_lint on the package: no error (its warnings are printed; the ones
# left are listed in doc/ros.md). The build folder is not linted.
set -uo pipefail
REPO=$1
LINT="$REPO/.venv/bin/catkin_lint"
[ -x "$LINT" ] || { echo "FAIL: $LINT missing (make deps installs it)"; exit 1; }
out=$(cd "$REPO" && ROS_DISTRO=noetic "$LINT" . 2>&1)
echo "$out" | grep -v "^catkin_lint: \(cannot load rosdep\|unknown dependencies\)"
errors=$(grep -c ": error:" <<<"$out" || true)
[ "$errors" = 0 ] || { echo "FAIL: catkin_lint reports $errors error(s)"; exit 1; }
echo "catkin_lint: no error, $(grep -c ': warning:' <<<"$out" || true) warning(s)"
