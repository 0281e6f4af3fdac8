#!/usr/bin/python3
"""groundtruth_node against a live master (run under test/ros/private_master.py):
started with `rosrun e2vins groundtruth_node`, it publishes /groundtruth/path
from a TUM file aligned to its first pose, re-aligns on the estimator's first
odometry, accumulates a live pose topic into a path and a TUM file at
shutdown, and refuses a bad parameter set with one fatal line.
Nodes it starts are stopped by their PID.
"""

import math
import os
import signal
import subprocess
import sys
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tools", "groundtruth"))

from launch_test_util import run_in_temp_dir  # noqa: E402
import rospy  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402
from nav_msgs.msg import Odometry, Path  # noqa: E402

from pose_text import read_pose_text, write_tum  # noqa: E402
from poses import Pose, quat_from_yaw, yaw_of  # noqa: E402

T0_NS = 1700000000 * 1000000000
FAILURES = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILURES.append(what)
    return ok


def trajectory(n=100):
    """A curve 0.05 s per pose, starting at (5, -3, 1) heading 0.7 rad."""
    out = []
    for i in range(n):
        yaw = 0.7 + 0.01 * i
        out.append(Pose(T0_NS + i * 50000000, (5.0 + 0.2 * i * math.cos(yaw), -3.0 + 0.2 * i * math.sin(yaw), 1.0),
                        quat_from_yaw(yaw)))
    return out


def start_node(log_dir, name, *params):
    log = open(os.path.join(log_dir, name + ".log"), "w")
    cmd = ["rosrun", "e2vins", "groundtruth_node", "__name:=" + name] + list(params)
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True), log


def stop_node(proc, sig=signal.SIGINT):
    if proc.poll() is None:
        os.killpg(proc.pid, sig)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def wait_path(topic, want_len, predicate=lambda m: True, timeout=30.0):
    """The first path on topic with want_len poses satisfying predicate, or the last seen."""
    seen = {"last": None}

    def on_path(msg):
        seen["last"] = msg
        if len(msg.poses) == want_len and predicate(msg):
            seen["good"] = msg

    sub = rospy.Subscriber(topic, Path, on_path)
    deadline = time.time() + timeout
    while time.time() < deadline and "good" not in seen and not rospy.is_shutdown():
        time.sleep(0.1)
    sub.unregister()
    return seen.get("good", seen["last"])


def pose_of(ps):
    p, o = ps.pose.position, ps.pose.orientation
    return (p.x, p.y, p.z), (o.x, o.y, o.z, o.w)


def near(a, b, tol=1e-6):
    return all(abs(x - y) < tol for x, y in zip(a, b))


def main(work):
    truth = trajectory()
    gt_file = os.path.join(work, "groundtruth.txt")
    write_tum(gt_file, truth)
    rospy.init_node("groundtruth_check", anonymous=True)
    procs = []
    try:
        # 1. from a file, aligned to its own first pose
        node, _ = start_node(work, "groundtruth", "_gt_file:=" + gt_file, "_min_interval:=0.0")
        procs.append(node)
        path = wait_path("/groundtruth/path", len(truth))
        if check(path is not None and len(path.poses) == len(truth),
                 "file path has %d poses (%s)" % (len(truth), "none" if path is None else len(path.poses))):
            check(path.header.frame_id == "world", "path frame is world")
            p0, q0 = pose_of(path.poses[0])
            check(near(p0, (0, 0, 0)) and abs(yaw_of(q0)) < 1e-6, "first pose at origin, zero yaw: %s" % (p0,))
            p99, _ = pose_of(path.poses[-1])
            d_true = math.dist(truth[0].p, truth[-1].p)
            check(abs(math.dist(p0, p99) - d_true) < 1e-6, "end-to-end distance kept (%.3f m)" % d_true)
            check(path.poses[40].header.stamp.to_nsec() == truth[40].stamp_ns, "pose stamps are the file's")

        # 2. the estimator's first odometry re-anchors the overlay
        odom_pub = rospy.Publisher("/e2vins_estimator/odometry", Odometry, queue_size=1, latch=True)
        odom = Odometry()
        odom.header.frame_id = "world"
        odom.header.stamp = rospy.Time(0, 0)
        odom.header.stamp.secs, odom.header.stamp.nsecs = divmod(truth[40].stamp_ns, 1000000000)
        odom.pose.pose.position.x, odom.pose.pose.position.y, odom.pose.pose.position.z = (1.0, 2.0, 3.0)
        o = odom.pose.pose.orientation
        o.x, o.y, o.z, o.w = quat_from_yaw(0.3)
        odom_pub.publish(odom)

        def anchored(msg):
            p, q = pose_of(msg.poses[40])
            return near(p, (1.0, 2.0, 3.0), 1e-5) and abs(yaw_of(q) - 0.3) < 1e-5

        path = wait_path("/groundtruth/path", len(truth), anchored)
        check(path is not None and anchored(path), "GT at the estimator's first stamp sits on its first pose")
        stop_node(node)

        # 3. live topic, no alignment, TUM file at shutdown
        tum_out = os.path.join(work, "live_tum.txt")
        live, _ = start_node(work, "groundtruth_live", "_gt_topic:=/odometry", "_align_to_first:=false",
                             "_min_interval:=0.0", "_tum_out:=" + tum_out)
        procs.append(live)
        pub = rospy.Publisher("/odometry", PoseStamped, queue_size=100)
        deadline = time.time() + 20
        while pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        check(pub.get_num_connections() > 0, "live node subscribed to /odometry")
        sent = truth[:30]
        for p in sent:
            m = PoseStamped()
            m.header.stamp.secs, m.header.stamp.nsecs = divmod(p.stamp_ns, 1000000000)
            m.pose.position.x, m.pose.position.y, m.pose.position.z = p.p
            q = m.pose.orientation
            q.x, q.y, q.z, q.w = p.q
            pub.publish(m)
            time.sleep(0.01)
        path = wait_path("/groundtruth_live/path", len(sent))
        if check(path is not None and len(path.poses) == len(sent), "live path accumulates %d poses" % len(sent)):
            check(all(near(pose_of(a)[0], b.p) for a, b in zip(path.poses, sent)), "live path is unaligned raw GT")
        stop_node(live)
        ok = os.path.isfile(tum_out)
        if check(ok, "TUM file written at shutdown"):
            back = read_pose_text(tum_out)
            check([p.stamp_ns for p in back] == [p.stamp_ns for p in sent], "TUM stamps exact")

        # 4. neither source: one fatal line, non-zero exit
        bad, log = start_node(work, "groundtruth_bad")
        procs.append(bad)
        try:
            code = bad.wait(timeout=30)
        except subprocess.TimeoutExpired:
            code = None
        log.close()
        with open(log.name) as fh:
            text = fh.read()
        check(code not in (None, 0), "node without a source exits non-zero (%s)" % code)
        check("set exactly one of ~gt_file and ~gt_topic" in text and "Traceback" not in text,
              "its message names the parameters: %r" % text.strip()[-120:])
    finally:
        for proc in procs:
            stop_node(proc)
    print("groundtruth node: %d failures" % len(FAILURES))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(run_in_temp_dir(main))
