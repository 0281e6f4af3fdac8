#!/bin/bash
# The install space: `cmake --install` of the build into a temporary prefix
# (what catkin_make install does into the workspace's install/), then, with
# only that prefix on the ROS paths: rospack finds the package there, every
# node the launch files start is installed and loads its libraries from the
# prefix, rosrun runs the offline runner on each shipped config, roslaunch
# resolves the launch files, and the ground-truth node imports its module.
set -euo pipefail
REPO=$1
BUILD=$2
WORK=$(mktemp -d /tmp/e2vins_install.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
PREFIX="$WORK/install"
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$BUILD" --prefix "$PREFIX" >"$WORK/install.log" 2>&1 || { cat "$WORK/install.log"; fail "cmake --install"; }

export ROS_PACKAGE_PATH="$PREFIX/share"
export CMAKE_PREFIX_PATH="$PREFIX:/usr"
export ROS_HOME="$WORK/ros_home" ROS_LOG_DIR="$WORK/ros_log"
unset LD_LIBRARY_PATH
[ "$(rospack find e2vins)" = "$PREFIX/share/e2vins" ] || fail "rospack finds $(rospack find e2vins)"

types=$(sed -nE 's/.*pkg="e2vins" type="([^"]+)".*/\1/p' "$REPO"/launch/*.launch | sort -u)
[ -n "$types" ] || fail "no e2vins nodes found in the launch files"
for t in $types; do
  exe="$PREFIX/lib/e2vins/$t"
  [ -x "$exe" ] || fail "launch files start $t, not installed as $exe"
  if [ "$(head -c 4 "$exe" | tail -c 3)" = ELF ]; then
    missing=$(ldd "$exe" | grep -E "not found|$BUILD" || true)
    [ -z "$missing" ] || fail "$t loads libraries from outside the prefix: $missing"
  fi
done

for cfg in "$PREFIX"/share/e2vins/config/*/*_imu.yaml; do
  rosrun e2vins e2vins_offline --print-config "$cfg" >"$WORK/printed.yaml" 2>"$WORK/print.err" ||
    { cat "$WORK/print.err"; fail "rosrun e2vins e2vins_offline --print-config $cfg"; }
  grep -q "^%YAML:1.0" "$WORK/printed.yaml" || fail "--print-config $cfg printed no YAML"
done

nodes=$(roslaunch --nodes e2vins e2vins.launch config:="$PREFIX/share/e2vins/config/ecmd/ecmd_left_mono_imu.yaml")
for n in /feature_tracker /event_frontend /e2vins_estimator; do
  grep -qx "$n" <<<"$nodes" || fail "roslaunch e2vins e2vins.launch from the install space lacks $n: $nodes"
done
for launch in ecmd.launch viode.launch; do
  roslaunch --nodes e2vins "$launch" >/dev/null 2>"$WORK/launch.err" || { cat "$WORK/launch.err"; fail "roslaunch --nodes e2vins $launch"; }
done

/usr/bin/python3 - "$PREFIX/lib/e2vins/groundtruth_node" <<'PY' || fail "groundtruth_node cannot import its module"
import runpy, sys
sys.argv = [sys.argv[1]]
try:
    runpy.run_path(sys.argv[0], run_name="not_main")  # imports path_node, does not start the node
except ImportError as e:
    sys.exit(str(e))
PY
echo "install space: $(wc -w <<<"$types") node types installed and loading from the prefix; rosrun, roslaunch, configs ok"
