#!/bin/bash
# catkin_lint on the package: no error and no warning (the tools/ scripts,
# which run from the source tree, are exempted in CMakeLists.txt).
set -uo pipefail
REPO=$1
LINT="$REPO/.venv/bin/catkin_lint"
[ -x "$LINT" ] || { echo "FAIL: $LINT missing (make deps installs it)"; exit 1; }
out=$(cd "$REPO" && ROS_DISTRO=noetic "$LINT" . 2>&1)
echo "$out" | grep -v "^catkin_lint: \(cannot load rosdep\|unknown dependencies\)"
problems=$(grep -cE ": (error|warning):" <<<"$out" || true)
[ "$problems" = 0 ] || { echo "FAIL: catkin_lint reports $problems error(s) or warning(s)"; exit 1; }
echo "catkin_lint: no error, no warning"
