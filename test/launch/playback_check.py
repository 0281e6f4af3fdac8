#!/usr/bin/python3
"""Bag playback through launch files (run under test/ros/private_master.py):
`rosbag play --clock` started by launch/rviz.launch ends the launch when the
bag ends, and groundtruth_node, running on sim time, turns the bag's
/odometry into a TUM file at shutdown whose stamps and positions are the bag's.
"""

import os
import subprocess
import sys

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tools", "groundtruth"))

from launch_test_util import run_in_temp_dir  # noqa: E402
import rosbag  # noqa: E402
import rospy  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402

from pose_text import read_pose_text  # noqa: E402


def main(work):
    bag_path, tum_out = os.path.join(work, "gt.bag"), os.path.join(work, "gt_tum.txt")
    sent = []
    with rosbag.Bag(bag_path, "w") as bag:
        for i in range(60):  # 3 s at 20 Hz
            m = Odometry()
            m.header.stamp = rospy.Time(1700000000, 0) + rospy.Duration(0.05 * i)
            m.header.frame_id = "world"
            m.pose.pose.position.x, m.pose.pose.position.y = 0.1 * i, -0.02 * i
            m.pose.pose.orientation.w = 1.0
            bag.write("/odometry", m, m.header.stamp)
            sent.append((m.header.stamp.to_nsec(), m.pose.pose.position.x, m.pose.pose.position.y))
    cmd = ["roslaunch", os.path.join(REPO, "test", "launch", "gt_playback.launch"),
           "bag:=" + bag_path, "tum_out:=" + tum_out]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        print("FAIL launch did not end with the bag within 120 s")
        return 1
    failures = []
    if proc.returncode != 0:
        failures.append("roslaunch exit code %d: %s" % (proc.returncode, proc.stderr.strip()[-300:]))
    if not os.path.isfile(tum_out):
        failures.append("no TUM file written at shutdown; launch output: %s" % proc.stdout.strip()[-300:])
    else:
        got = [(p.stamp_ns, p.p[0], p.p[1]) for p in read_pose_text(tum_out)]
        # the node may miss the very first messages while subscribing: most must arrive, all must match
        if len(got) < 0.8 * len(sent):
            failures.append("only %d of %d poses arrived" % (len(got), len(sent)))
        by_stamp = {s[0]: s for s in sent}
        bad = [g for g in got if g[0] not in by_stamp or abs(g[1] - by_stamp[g[0]][1]) > 1e-9
               or abs(g[2] - by_stamp[g[0]][2]) > 1e-9]
        if bad:
            failures.append("%d poses differ from the bag, e.g. %r" % (len(bad), bad[0]))
        print("ok   %d of %d bag poses in %s" % (len(got), len(sent), tum_out) if not failures else "")
    for f in failures:
        print("FAIL " + f)
    print("playback: %d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(run_in_temp_dir(main))
